<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="UltraSpine2D" instantiationToken="{5b1d6c2e-8f0a-4d3b-9a51-2d0000000002}" description="ULTRA Spine tensegrity robot, planar: one moving vertebra on four cables; inputs are the cables' rest lengths" author="UltraSpine" version="0.1.0" license="MIT" generationTool="ultraspine xtask" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="UltraSpine2D" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="UltraSpine2D" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false" fixedInternalStepSize="0.001"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: rejected calls and values (always logged)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logEvents" description="Lifecycle events: instantiate, initialize, reset, state restore"/>
    <Category name="logAll" description="Everything above"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="1.0" tolerance="1e-6" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time" unit="s"/>
    <Float64 name="stiffness" valueReference="1" causality="parameter" variability="tunable" initial="exact" description="Cable stiffness k" unit="N/m" start="2000.0"/>
    <Float64 name="damping" valueReference="2" causality="parameter" variability="tunable" initial="exact" description="Cable damping c" unit="N.s/m" start="50.0"/>
    <Float64 name="gravity" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration along -z" unit="m/s2" start="9.8"/>
    <Float64 name="node_mass" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Mass of every node" unit="kg" start="0.034"/>
    <Float64 name="internal_step" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Fixed internal integration step h (&gt;= 1e-9 s); a communication step that is not a whole number of h ends at the grid point t0 + n h nearest its end (a Warning is logged once per run)" unit="s" start="0.001"/>
    <Int32 name="variant" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Cable law: 0 physical, 1 legacy (tcst2018)" start="0"/>
    <Int32 name="integrator" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Integrator: 0 forward Euler, 1 RK4, 2 legacy staging" start="1"/>
    <Boolean name="noise" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="Additive seeded state disturbance after every control period" start="false"/>
    <Int32 name="noise_seed" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Seed of the disturbance (&gt;= 0)" start="0"/>
    <Int32 name="max_internal_steps_per_communication_step" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="Most internal steps one communication step may take (&gt;= 1); a longer step is refused with Error instead of running unbounded (default 10000000)" start="10000000"/>
    <Float64 name="rest_length[1]" valueReference="1000" causality="input" variability="continuous" description="Rest length of cable 1" unit="m" start="0.0975"/>
    <Float64 name="rest_length[2]" valueReference="1001" causality="input" variability="continuous" description="Rest length of cable 2" unit="m" start="0.0975"/>
    <Float64 name="rest_length[3]" valueReference="1002" causality="input" variability="continuous" description="Rest length of cable 3" unit="m" start="0.13130681407436554"/>
    <Float64 name="rest_length[4]" valueReference="1003" causality="input" variability="continuous" description="Rest length of cable 4" unit="m" start="0.13130681407436554"/>
    <Float64 name="state[1]" valueReference="2000" causality="output" variability="continuous" initial="calculated" description="State: x" unit="m"/>
    <Float64 name="state[2]" valueReference="2001" causality="output" variability="continuous" initial="calculated" description="State: z" unit="m"/>
    <Float64 name="state[3]" valueReference="2002" causality="output" variability="continuous" initial="calculated" description="State: theta" unit="rad"/>
    <Float64 name="state[4]" valueReference="2003" causality="output" variability="continuous" initial="calculated" description="State: dx/dt" unit="m/s"/>
    <Float64 name="state[5]" valueReference="2004" causality="output" variability="continuous" initial="calculated" description="State: dz/dt" unit="m/s"/>
    <Float64 name="state[6]" valueReference="2005" causality="output" variability="continuous" initial="calculated" description="State: dtheta/dt" unit="rad/s"/>
    <Float64 name="tension[1]" valueReference="3000" causality="output" variability="continuous" initial="calculated" description="Tension of cable 1" unit="N"/>
    <Float64 name="tension[2]" valueReference="3001" causality="output" variability="continuous" initial="calculated" description="Tension of cable 2" unit="N"/>
    <Float64 name="tension[3]" valueReference="3002" causality="output" variability="continuous" initial="calculated" description="Tension of cable 3" unit="N"/>
    <Float64 name="tension[4]" valueReference="3003" causality="output" variability="continuous" initial="calculated" description="Tension of cable 4" unit="N"/>
    <Float64 name="cable_length[1]" valueReference="4000" causality="output" variability="continuous" initial="calculated" description="Length of cable 1" unit="m"/>
    <Float64 name="cable_length[2]" valueReference="4001" causality="output" variability="continuous" initial="calculated" description="Length of cable 2" unit="m"/>
    <Float64 name="cable_length[3]" valueReference="4002" causality="output" variability="continuous" initial="calculated" description="Length of cable 3" unit="m"/>
    <Float64 name="cable_length[4]" valueReference="4003" causality="output" variability="continuous" initial="calculated" description="Length of cable 4" unit="m"/>
    <Float64 name="initial_state[1]" valueReference="5000" causality="parameter" variability="fixed" initial="exact" description="Initial state: x" unit="m" start="0.0"/>
    <Float64 name="initial_state[2]" valueReference="5001" causality="parameter" variability="fixed" initial="exact" description="Initial state: z" unit="m" start="0.1"/>
    <Float64 name="initial_state[3]" valueReference="5002" causality="parameter" variability="fixed" initial="exact" description="Initial state: theta" unit="rad" start="0.0"/>
    <Float64 name="initial_state[4]" valueReference="5003" causality="parameter" variability="fixed" initial="exact" description="Initial state: dx/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[5]" valueReference="5004" causality="parameter" variability="fixed" initial="exact" description="Initial state: dz/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[6]" valueReference="5005" causality="parameter" variability="fixed" initial="exact" description="Initial state: dtheta/dt" unit="rad/s" start="0.0"/>
    <Float64 name="der(state[1])" valueReference="6000" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[1]" unit="m/s" derivative="2000"/>
    <Float64 name="der(state[2])" valueReference="6001" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[2]" unit="m/s" derivative="2001"/>
    <Float64 name="der(state[3])" valueReference="6002" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[3]" unit="rad/s" derivative="2002"/>
    <Float64 name="der(state[4])" valueReference="6003" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[4]" unit="m/s2" derivative="2003"/>
    <Float64 name="der(state[5])" valueReference="6004" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[5]" unit="m/s2" derivative="2004"/>
    <Float64 name="der(state[6])" valueReference="6005" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[6]" unit="rad/s2" derivative="2005"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2000"/>
    <Output valueReference="2001"/>
    <Output valueReference="2002"/>
    <Output valueReference="2003"/>
    <Output valueReference="2004"/>
    <Output valueReference="2005"/>
    <Output valueReference="3000"/>
    <Output valueReference="3001"/>
    <Output valueReference="3002"/>
    <Output valueReference="3003"/>
    <Output valueReference="4000"/>
    <Output valueReference="4001"/>
    <Output valueReference="4002"/>
    <Output valueReference="4003"/>
    <ContinuousStateDerivative valueReference="6000"/>
    <ContinuousStateDerivative valueReference="6001"/>
    <ContinuousStateDerivative valueReference="6002"/>
    <ContinuousStateDerivative valueReference="6003"/>
    <ContinuousStateDerivative valueReference="6004"/>
    <ContinuousStateDerivative valueReference="6005"/>
    <InitialUnknown valueReference="2000"/>
    <InitialUnknown valueReference="2001"/>
    <InitialUnknown valueReference="2002"/>
    <InitialUnknown valueReference="2003"/>
    <InitialUnknown valueReference="2004"/>
    <InitialUnknown valueReference="2005"/>
    <InitialUnknown valueReference="3000"/>
    <InitialUnknown valueReference="3001"/>
    <InitialUnknown valueReference="3002"/>
    <InitialUnknown valueReference="3003"/>
    <InitialUnknown valueReference="4000"/>
    <InitialUnknown valueReference="4001"/>
    <InitialUnknown valueReference="4002"/>
    <InitialUnknown valueReference="4003"/>
    <InitialUnknown valueReference="6000"/>
    <InitialUnknown valueReference="6001"/>
    <InitialUnknown valueReference="6002"/>
    <InitialUnknown valueReference="6003"/>
    <InitialUnknown valueReference="6004"/>
    <InitialUnknown valueReference="6005"/>
  </ModelStructure>
</fmiModelDescription>
