<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="UltraSpine2D" guid="{5b1d6c2e-8f0a-4d3b-9a51-2d0000000002}" description="ULTRA Spine tensegrity robot, planar: one moving vertebra on four cables; inputs are the cables' rest lengths" author="UltraSpine" version="0.1.0" license="MIT" generationTool="ultraspine xtask" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="UltraSpine2D" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="UltraSpine2D" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <!-- index 1 -->
    <ScalarVariable name="stiffness" valueReference="1" causality="parameter" variability="tunable" initial="exact" description="Cable stiffness k">
      <Real unit="N/m" start="2000.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="damping" valueReference="2" causality="parameter" variability="tunable" initial="exact" description="Cable damping c">
      <Real unit="N.s/m" start="50.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="gravity" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration along -z">
      <Real unit="m/s2" start="9.8"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="node_mass" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Mass of every node">
      <Real unit="kg" start="0.034"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="internal_step" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Fixed internal integration step h (&gt;= 1e-9 s); a communication step that is not a whole number of h ends at the grid point t0 + n h nearest its end (a Warning is logged once per run)">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="variant" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Cable law: 0 physical, 1 legacy (tcst2018)">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="integrator" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Integrator: 0 forward Euler, 1 RK4, 2 legacy staging">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="noise" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="Additive seeded state disturbance after every control period">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="noise_seed" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Seed of the disturbance (&gt;= 0)">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="max_internal_steps_per_communication_step" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="Most internal steps one communication step may take (&gt;= 1); a longer step is refused with Error instead of running unbounded (default 10000000)">
      <Integer start="10000000"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="rest_length[1]" valueReference="1000" causality="input" variability="continuous" description="Rest length of cable 1">
      <Real unit="m" start="0.0975"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="rest_length[2]" valueReference="1001" causality="input" variability="continuous" description="Rest length of cable 2">
      <Real unit="m" start="0.0975"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="rest_length[3]" valueReference="1002" causality="input" variability="continuous" description="Rest length of cable 3">
      <Real unit="m" start="0.13130681407436554"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="rest_length[4]" valueReference="1003" causality="input" variability="continuous" description="Rest length of cable 4">
      <Real unit="m" start="0.13130681407436554"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="state[1]" valueReference="2000" causality="output" variability="continuous" initial="calculated" description="State: x">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="state[2]" valueReference="2001" causality="output" variability="continuous" initial="calculated" description="State: z">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="state[3]" valueReference="2002" causality="output" variability="continuous" initial="calculated" description="State: theta">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="state[4]" valueReference="2003" causality="output" variability="continuous" initial="calculated" description="State: dx/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="state[5]" valueReference="2004" causality="output" variability="continuous" initial="calculated" description="State: dz/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="state[6]" valueReference="2005" causality="output" variability="continuous" initial="calculated" description="State: dtheta/dt">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="tension[1]" valueReference="3000" causality="output" variability="continuous" initial="calculated" description="Tension of cable 1">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="tension[2]" valueReference="3001" causality="output" variability="continuous" initial="calculated" description="Tension of cable 2">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="tension[3]" valueReference="3002" causality="output" variability="continuous" initial="calculated" description="Tension of cable 3">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="tension[4]" valueReference="3003" causality="output" variability="continuous" initial="calculated" description="Tension of cable 4">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="cable_length[1]" valueReference="4000" causality="output" variability="continuous" initial="calculated" description="Length of cable 1">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="cable_length[2]" valueReference="4001" causality="output" variability="continuous" initial="calculated" description="Length of cable 2">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="cable_length[3]" valueReference="4002" causality="output" variability="continuous" initial="calculated" description="Length of cable 3">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="cable_length[4]" valueReference="4003" causality="output" variability="continuous" initial="calculated" description="Length of cable 4">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="initial_state[1]" valueReference="5000" causality="parameter" variability="fixed" initial="exact" description="Initial state: x">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="initial_state[2]" valueReference="5001" causality="parameter" variability="fixed" initial="exact" description="Initial state: z">
      <Real unit="m" start="0.1"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="initial_state[3]" valueReference="5002" causality="parameter" variability="fixed" initial="exact" description="Initial state: theta">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="initial_state[4]" valueReference="5003" causality="parameter" variability="fixed" initial="exact" description="Initial state: dx/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="initial_state[5]" valueReference="5004" causality="parameter" variability="fixed" initial="exact" description="Initial state: dz/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="initial_state[6]" valueReference="5005" causality="parameter" variability="fixed" initial="exact" description="Initial state: dtheta/dt">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="der(state[1])" valueReference="6000" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[1]">
      <Real unit="m/s" derivative="15"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="der(state[2])" valueReference="6001" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[2]">
      <Real unit="m/s" derivative="16"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="der(state[3])" valueReference="6002" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[3]">
      <Real unit="rad/s" derivative="17"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="der(state[4])" valueReference="6003" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[4]">
      <Real unit="m/s2" derivative="18"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="der(state[5])" valueReference="6004" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[5]">
      <Real unit="m/s2" derivative="19"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="der(state[6])" valueReference="6005" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[6]">
      <Real unit="rad/s2" derivative="20"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
    </Outputs>
    <Derivatives>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
