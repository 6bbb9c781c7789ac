<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="UltraSpine3D" instantiationToken="{5b1d6c2e-8f0a-4d3b-9a51-3d0000000003}" description="ULTRA Spine tensegrity robot, spatial: three moving vertebrae on 24 cables; inputs are the cables' rest lengths" author="UltraSpine" version="0.1.0" license="MIT" generationTool="ultraspine xtask" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="UltraSpine3D" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="UltraSpine3D" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false" fixedInternalStepSize="0.0001"/>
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
  <DefaultExperiment startTime="0.0" stopTime="0.2" tolerance="1e-6" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time" unit="s"/>
    <Float64 name="stiffness" valueReference="1" causality="parameter" variability="tunable" initial="exact" description="Cable stiffness k" unit="N/m" start="2000.0"/>
    <Float64 name="damping" valueReference="2" causality="parameter" variability="tunable" initial="exact" description="Cable damping c" unit="N.s/m" start="100.0"/>
    <Float64 name="gravity" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration along -z" unit="m/s2" start="9.81"/>
    <Float64 name="node_mass" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Mass of every node" unit="kg" start="0.03408"/>
    <Float64 name="internal_step" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Fixed internal integration step h (&gt;= 1e-9 s); a communication step that is not a whole number of h ends at the grid point t0 + n h nearest its end (a Warning is logged once per run)" unit="s" start="0.0001"/>
    <Int32 name="variant" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Cable law: 0 physical, 1 legacy (acc2017)" start="0"/>
    <Int32 name="integrator" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Integrator: 0 forward Euler, 1 RK4, 2 legacy staging" start="1"/>
    <Boolean name="noise" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="Additive seeded state disturbance after every control period" start="false"/>
    <Int32 name="noise_seed" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Seed of the disturbance (&gt;= 0)" start="0"/>
    <Int32 name="max_internal_steps_per_communication_step" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="Most internal steps one communication step may take (&gt;= 1); a longer step is refused with Error instead of running unbounded (default 10000000)" start="10000000"/>
    <Float64 name="rest_length[1]" valueReference="1000" causality="input" variability="continuous" description="Rest length of cable 1" unit="m" start="0.0975"/>
    <Float64 name="rest_length[2]" valueReference="1001" causality="input" variability="continuous" description="Rest length of cable 2" unit="m" start="0.0975"/>
    <Float64 name="rest_length[3]" valueReference="1002" causality="input" variability="continuous" description="Rest length of cable 3" unit="m" start="0.09749999999999999"/>
    <Float64 name="rest_length[4]" valueReference="1003" causality="input" variability="continuous" description="Rest length of cable 4" unit="m" start="0.09749999999999999"/>
    <Float64 name="rest_length[5]" valueReference="1004" causality="input" variability="continuous" description="Rest length of cable 5" unit="m" start="0.17848760330758345"/>
    <Float64 name="rest_length[6]" valueReference="1005" causality="input" variability="continuous" description="Rest length of cable 6" unit="m" start="0.17848760330758345"/>
    <Float64 name="rest_length[7]" valueReference="1006" causality="input" variability="continuous" description="Rest length of cable 7" unit="m" start="0.17848760330758345"/>
    <Float64 name="rest_length[8]" valueReference="1007" causality="input" variability="continuous" description="Rest length of cable 8" unit="m" start="0.17848760330758345"/>
    <Float64 name="rest_length[9]" valueReference="1008" causality="input" variability="continuous" description="Rest length of cable 9" unit="m" start="0.09749999999999999"/>
    <Float64 name="rest_length[10]" valueReference="1009" causality="input" variability="continuous" description="Rest length of cable 10" unit="m" start="0.09749999999999999"/>
    <Float64 name="rest_length[11]" valueReference="1010" causality="input" variability="continuous" description="Rest length of cable 11" unit="m" start="0.09750000000000003"/>
    <Float64 name="rest_length[12]" valueReference="1011" causality="input" variability="continuous" description="Rest length of cable 12" unit="m" start="0.09750000000000003"/>
    <Float64 name="rest_length[13]" valueReference="1012" causality="input" variability="continuous" description="Rest length of cable 13" unit="m" start="0.17928327262647825"/>
    <Float64 name="rest_length[14]" valueReference="1013" causality="input" variability="continuous" description="Rest length of cable 14" unit="m" start="0.17928327262647825"/>
    <Float64 name="rest_length[15]" valueReference="1014" causality="input" variability="continuous" description="Rest length of cable 15" unit="m" start="0.17928327262647825"/>
    <Float64 name="rest_length[16]" valueReference="1015" causality="input" variability="continuous" description="Rest length of cable 16" unit="m" start="0.17928327262647825"/>
    <Float64 name="rest_length[17]" valueReference="1016" causality="input" variability="continuous" description="Rest length of cable 17" unit="m" start="0.09750000000000003"/>
    <Float64 name="rest_length[18]" valueReference="1017" causality="input" variability="continuous" description="Rest length of cable 18" unit="m" start="0.09750000000000003"/>
    <Float64 name="rest_length[19]" valueReference="1018" causality="input" variability="continuous" description="Rest length of cable 19" unit="m" start="0.09750000000000003"/>
    <Float64 name="rest_length[20]" valueReference="1019" causality="input" variability="continuous" description="Rest length of cable 20" unit="m" start="0.09750000000000003"/>
    <Float64 name="rest_length[21]" valueReference="1020" causality="input" variability="continuous" description="Rest length of cable 21" unit="m" start="0.18007894194537305"/>
    <Float64 name="rest_length[22]" valueReference="1021" causality="input" variability="continuous" description="Rest length of cable 22" unit="m" start="0.18007894194537305"/>
    <Float64 name="rest_length[23]" valueReference="1022" causality="input" variability="continuous" description="Rest length of cable 23" unit="m" start="0.18007894194537305"/>
    <Float64 name="rest_length[24]" valueReference="1023" causality="input" variability="continuous" description="Rest length of cable 24" unit="m" start="0.18007894194537305"/>
    <Float64 name="state[1]" valueReference="2000" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 x" unit="m"/>
    <Float64 name="state[2]" valueReference="2001" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 y" unit="m"/>
    <Float64 name="state[3]" valueReference="2002" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 z" unit="m"/>
    <Float64 name="state[4]" valueReference="2003" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 T" unit="rad"/>
    <Float64 name="state[5]" valueReference="2004" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 G" unit="rad"/>
    <Float64 name="state[6]" valueReference="2005" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 P" unit="rad"/>
    <Float64 name="state[7]" valueReference="2006" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dx/dt" unit="m/s"/>
    <Float64 name="state[8]" valueReference="2007" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dy/dt" unit="m/s"/>
    <Float64 name="state[9]" valueReference="2008" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dz/dt" unit="m/s"/>
    <Float64 name="state[10]" valueReference="2009" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dT/dt" unit="rad/s"/>
    <Float64 name="state[11]" valueReference="2010" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dG/dt" unit="rad/s"/>
    <Float64 name="state[12]" valueReference="2011" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dP/dt" unit="rad/s"/>
    <Float64 name="state[13]" valueReference="2012" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 x" unit="m"/>
    <Float64 name="state[14]" valueReference="2013" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 y" unit="m"/>
    <Float64 name="state[15]" valueReference="2014" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 z" unit="m"/>
    <Float64 name="state[16]" valueReference="2015" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 T" unit="rad"/>
    <Float64 name="state[17]" valueReference="2016" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 G" unit="rad"/>
    <Float64 name="state[18]" valueReference="2017" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 P" unit="rad"/>
    <Float64 name="state[19]" valueReference="2018" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dx/dt" unit="m/s"/>
    <Float64 name="state[20]" valueReference="2019" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dy/dt" unit="m/s"/>
    <Float64 name="state[21]" valueReference="2020" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dz/dt" unit="m/s"/>
    <Float64 name="state[22]" valueReference="2021" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dT/dt" unit="rad/s"/>
    <Float64 name="state[23]" valueReference="2022" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dG/dt" unit="rad/s"/>
    <Float64 name="state[24]" valueReference="2023" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dP/dt" unit="rad/s"/>
    <Float64 name="state[25]" valueReference="2024" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 x" unit="m"/>
    <Float64 name="state[26]" valueReference="2025" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 y" unit="m"/>
    <Float64 name="state[27]" valueReference="2026" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 z" unit="m"/>
    <Float64 name="state[28]" valueReference="2027" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 T" unit="rad"/>
    <Float64 name="state[29]" valueReference="2028" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 G" unit="rad"/>
    <Float64 name="state[30]" valueReference="2029" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 P" unit="rad"/>
    <Float64 name="state[31]" valueReference="2030" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dx/dt" unit="m/s"/>
    <Float64 name="state[32]" valueReference="2031" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dy/dt" unit="m/s"/>
    <Float64 name="state[33]" valueReference="2032" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dz/dt" unit="m/s"/>
    <Float64 name="state[34]" valueReference="2033" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dT/dt" unit="rad/s"/>
    <Float64 name="state[35]" valueReference="2034" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dG/dt" unit="rad/s"/>
    <Float64 name="state[36]" valueReference="2035" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dP/dt" unit="rad/s"/>
    <Float64 name="tension[1]" valueReference="3000" causality="output" variability="continuous" initial="calculated" description="Tension of cable 1" unit="N"/>
    <Float64 name="tension[2]" valueReference="3001" causality="output" variability="continuous" initial="calculated" description="Tension of cable 2" unit="N"/>
    <Float64 name="tension[3]" valueReference="3002" causality="output" variability="continuous" initial="calculated" description="Tension of cable 3" unit="N"/>
    <Float64 name="tension[4]" valueReference="3003" causality="output" variability="continuous" initial="calculated" description="Tension of cable 4" unit="N"/>
    <Float64 name="tension[5]" valueReference="3004" causality="output" variability="continuous" initial="calculated" description="Tension of cable 5" unit="N"/>
    <Float64 name="tension[6]" valueReference="3005" causality="output" variability="continuous" initial="calculated" description="Tension of cable 6" unit="N"/>
    <Float64 name="tension[7]" valueReference="3006" causality="output" variability="continuous" initial="calculated" description="Tension of cable 7" unit="N"/>
    <Float64 name="tension[8]" valueReference="3007" causality="output" variability="continuous" initial="calculated" description="Tension of cable 8" unit="N"/>
    <Float64 name="tension[9]" valueReference="3008" causality="output" variability="continuous" initial="calculated" description="Tension of cable 9" unit="N"/>
    <Float64 name="tension[10]" valueReference="3009" causality="output" variability="continuous" initial="calculated" description="Tension of cable 10" unit="N"/>
    <Float64 name="tension[11]" valueReference="3010" causality="output" variability="continuous" initial="calculated" description="Tension of cable 11" unit="N"/>
    <Float64 name="tension[12]" valueReference="3011" causality="output" variability="continuous" initial="calculated" description="Tension of cable 12" unit="N"/>
    <Float64 name="tension[13]" valueReference="3012" causality="output" variability="continuous" initial="calculated" description="Tension of cable 13" unit="N"/>
    <Float64 name="tension[14]" valueReference="3013" causality="output" variability="continuous" initial="calculated" description="Tension of cable 14" unit="N"/>
    <Float64 name="tension[15]" valueReference="3014" causality="output" variability="continuous" initial="calculated" description="Tension of cable 15" unit="N"/>
    <Float64 name="tension[16]" valueReference="3015" causality="output" variability="continuous" initial="calculated" description="Tension of cable 16" unit="N"/>
    <Float64 name="tension[17]" valueReference="3016" causality="output" variability="continuous" initial="calculated" description="Tension of cable 17" unit="N"/>
    <Float64 name="tension[18]" valueReference="3017" causality="output" variability="continuous" initial="calculated" description="Tension of cable 18" unit="N"/>
    <Float64 name="tension[19]" valueReference="3018" causality="output" variability="continuous" initial="calculated" description="Tension of cable 19" unit="N"/>
    <Float64 name="tension[20]" valueReference="3019" causality="output" variability="continuous" initial="calculated" description="Tension of cable 20" unit="N"/>
    <Float64 name="tension[21]" valueReference="3020" causality="output" variability="continuous" initial="calculated" description="Tension of cable 21" unit="N"/>
    <Float64 name="tension[22]" valueReference="3021" causality="output" variability="continuous" initial="calculated" description="Tension of cable 22" unit="N"/>
    <Float64 name="tension[23]" valueReference="3022" causality="output" variability="continuous" initial="calculated" description="Tension of cable 23" unit="N"/>
    <Float64 name="tension[24]" valueReference="3023" causality="output" variability="continuous" initial="calculated" description="Tension of cable 24" unit="N"/>
    <Float64 name="cable_length[1]" valueReference="4000" causality="output" variability="continuous" initial="calculated" description="Length of cable 1" unit="m"/>
    <Float64 name="cable_length[2]" valueReference="4001" causality="output" variability="continuous" initial="calculated" description="Length of cable 2" unit="m"/>
    <Float64 name="cable_length[3]" valueReference="4002" causality="output" variability="continuous" initial="calculated" description="Length of cable 3" unit="m"/>
    <Float64 name="cable_length[4]" valueReference="4003" causality="output" variability="continuous" initial="calculated" description="Length of cable 4" unit="m"/>
    <Float64 name="cable_length[5]" valueReference="4004" causality="output" variability="continuous" initial="calculated" description="Length of cable 5" unit="m"/>
    <Float64 name="cable_length[6]" valueReference="4005" causality="output" variability="continuous" initial="calculated" description="Length of cable 6" unit="m"/>
    <Float64 name="cable_length[7]" valueReference="4006" causality="output" variability="continuous" initial="calculated" description="Length of cable 7" unit="m"/>
    <Float64 name="cable_length[8]" valueReference="4007" causality="output" variability="continuous" initial="calculated" description="Length of cable 8" unit="m"/>
    <Float64 name="cable_length[9]" valueReference="4008" causality="output" variability="continuous" initial="calculated" description="Length of cable 9" unit="m"/>
    <Float64 name="cable_length[10]" valueReference="4009" causality="output" variability="continuous" initial="calculated" description="Length of cable 10" unit="m"/>
    <Float64 name="cable_length[11]" valueReference="4010" causality="output" variability="continuous" initial="calculated" description="Length of cable 11" unit="m"/>
    <Float64 name="cable_length[12]" valueReference="4011" causality="output" variability="continuous" initial="calculated" description="Length of cable 12" unit="m"/>
    <Float64 name="cable_length[13]" valueReference="4012" causality="output" variability="continuous" initial="calculated" description="Length of cable 13" unit="m"/>
    <Float64 name="cable_length[14]" valueReference="4013" causality="output" variability="continuous" initial="calculated" description="Length of cable 14" unit="m"/>
    <Float64 name="cable_length[15]" valueReference="4014" causality="output" variability="continuous" initial="calculated" description="Length of cable 15" unit="m"/>
    <Float64 name="cable_length[16]" valueReference="4015" causality="output" variability="continuous" initial="calculated" description="Length of cable 16" unit="m"/>
    <Float64 name="cable_length[17]" valueReference="4016" causality="output" variability="continuous" initial="calculated" description="Length of cable 17" unit="m"/>
    <Float64 name="cable_length[18]" valueReference="4017" causality="output" variability="continuous" initial="calculated" description="Length of cable 18" unit="m"/>
    <Float64 name="cable_length[19]" valueReference="4018" causality="output" variability="continuous" initial="calculated" description="Length of cable 19" unit="m"/>
    <Float64 name="cable_length[20]" valueReference="4019" causality="output" variability="continuous" initial="calculated" description="Length of cable 20" unit="m"/>
    <Float64 name="cable_length[21]" valueReference="4020" causality="output" variability="continuous" initial="calculated" description="Length of cable 21" unit="m"/>
    <Float64 name="cable_length[22]" valueReference="4021" causality="output" variability="continuous" initial="calculated" description="Length of cable 22" unit="m"/>
    <Float64 name="cable_length[23]" valueReference="4022" causality="output" variability="continuous" initial="calculated" description="Length of cable 23" unit="m"/>
    <Float64 name="cable_length[24]" valueReference="4023" causality="output" variability="continuous" initial="calculated" description="Length of cable 24" unit="m"/>
    <Float64 name="initial_state[1]" valueReference="5000" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 x" unit="m" start="0.0"/>
    <Float64 name="initial_state[2]" valueReference="5001" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 y" unit="m" start="0.0"/>
    <Float64 name="initial_state[3]" valueReference="5002" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 z" unit="m" start="0.1"/>
    <Float64 name="initial_state[4]" valueReference="5003" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 T" unit="rad" start="0.0"/>
    <Float64 name="initial_state[5]" valueReference="5004" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 G" unit="rad" start="0.0"/>
    <Float64 name="initial_state[6]" valueReference="5005" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 P" unit="rad" start="0.0"/>
    <Float64 name="initial_state[7]" valueReference="5006" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dx/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[8]" valueReference="5007" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dy/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[9]" valueReference="5008" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dz/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[10]" valueReference="5009" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dT/dt" unit="rad/s" start="0.0"/>
    <Float64 name="initial_state[11]" valueReference="5010" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dG/dt" unit="rad/s" start="0.0"/>
    <Float64 name="initial_state[12]" valueReference="5011" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dP/dt" unit="rad/s" start="0.0"/>
    <Float64 name="initial_state[13]" valueReference="5012" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 x" unit="m" start="0.0"/>
    <Float64 name="initial_state[14]" valueReference="5013" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 y" unit="m" start="0.0"/>
    <Float64 name="initial_state[15]" valueReference="5014" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 z" unit="m" start="0.2"/>
    <Float64 name="initial_state[16]" valueReference="5015" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 T" unit="rad" start="0.0"/>
    <Float64 name="initial_state[17]" valueReference="5016" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 G" unit="rad" start="0.0"/>
    <Float64 name="initial_state[18]" valueReference="5017" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 P" unit="rad" start="0.0"/>
    <Float64 name="initial_state[19]" valueReference="5018" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dx/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[20]" valueReference="5019" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dy/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[21]" valueReference="5020" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dz/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[22]" valueReference="5021" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dT/dt" unit="rad/s" start="0.0"/>
    <Float64 name="initial_state[23]" valueReference="5022" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dG/dt" unit="rad/s" start="0.0"/>
    <Float64 name="initial_state[24]" valueReference="5023" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dP/dt" unit="rad/s" start="0.0"/>
    <Float64 name="initial_state[25]" valueReference="5024" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 x" unit="m" start="0.0"/>
    <Float64 name="initial_state[26]" valueReference="5025" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 y" unit="m" start="0.0"/>
    <Float64 name="initial_state[27]" valueReference="5026" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 z" unit="m" start="0.30000000000000004"/>
    <Float64 name="initial_state[28]" valueReference="5027" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 T" unit="rad" start="0.0"/>
    <Float64 name="initial_state[29]" valueReference="5028" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 G" unit="rad" start="0.0"/>
    <Float64 name="initial_state[30]" valueReference="5029" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 P" unit="rad" start="0.0"/>
    <Float64 name="initial_state[31]" valueReference="5030" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dx/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[32]" valueReference="5031" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dy/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[33]" valueReference="5032" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dz/dt" unit="m/s" start="0.0"/>
    <Float64 name="initial_state[34]" valueReference="5033" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dT/dt" unit="rad/s" start="0.0"/>
    <Float64 name="initial_state[35]" valueReference="5034" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dG/dt" unit="rad/s" start="0.0"/>
    <Float64 name="initial_state[36]" valueReference="5035" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dP/dt" unit="rad/s" start="0.0"/>
    <Float64 name="der(state[1])" valueReference="6000" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[1]" unit="m/s" derivative="2000"/>
    <Float64 name="der(state[2])" valueReference="6001" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[2]" unit="m/s" derivative="2001"/>
    <Float64 name="der(state[3])" valueReference="6002" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[3]" unit="m/s" derivative="2002"/>
    <Float64 name="der(state[4])" valueReference="6003" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[4]" unit="rad/s" derivative="2003"/>
    <Float64 name="der(state[5])" valueReference="6004" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[5]" unit="rad/s" derivative="2004"/>
    <Float64 name="der(state[6])" valueReference="6005" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[6]" unit="rad/s" derivative="2005"/>
    <Float64 name="der(state[7])" valueReference="6006" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[7]" unit="m/s2" derivative="2006"/>
    <Float64 name="der(state[8])" valueReference="6007" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[8]" unit="m/s2" derivative="2007"/>
    <Float64 name="der(state[9])" valueReference="6008" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[9]" unit="m/s2" derivative="2008"/>
    <Float64 name="der(state[10])" valueReference="6009" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[10]" unit="rad/s2" derivative="2009"/>
    <Float64 name="der(state[11])" valueReference="6010" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[11]" unit="rad/s2" derivative="2010"/>
    <Float64 name="der(state[12])" valueReference="6011" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[12]" unit="rad/s2" derivative="2011"/>
    <Float64 name="der(state[13])" valueReference="6012" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[13]" unit="m/s" derivative="2012"/>
    <Float64 name="der(state[14])" valueReference="6013" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[14]" unit="m/s" derivative="2013"/>
    <Float64 name="der(state[15])" valueReference="6014" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[15]" unit="m/s" derivative="2014"/>
    <Float64 name="der(state[16])" valueReference="6015" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[16]" unit="rad/s" derivative="2015"/>
    <Float64 name="der(state[17])" valueReference="6016" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[17]" unit="rad/s" derivative="2016"/>
    <Float64 name="der(state[18])" valueReference="6017" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[18]" unit="rad/s" derivative="2017"/>
    <Float64 name="der(state[19])" valueReference="6018" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[19]" unit="m/s2" derivative="2018"/>
    <Float64 name="der(state[20])" valueReference="6019" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[20]" unit="m/s2" derivative="2019"/>
    <Float64 name="der(state[21])" valueReference="6020" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[21]" unit="m/s2" derivative="2020"/>
    <Float64 name="der(state[22])" valueReference="6021" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[22]" unit="rad/s2" derivative="2021"/>
    <Float64 name="der(state[23])" valueReference="6022" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[23]" unit="rad/s2" derivative="2022"/>
    <Float64 name="der(state[24])" valueReference="6023" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[24]" unit="rad/s2" derivative="2023"/>
    <Float64 name="der(state[25])" valueReference="6024" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[25]" unit="m/s" derivative="2024"/>
    <Float64 name="der(state[26])" valueReference="6025" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[26]" unit="m/s" derivative="2025"/>
    <Float64 name="der(state[27])" valueReference="6026" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[27]" unit="m/s" derivative="2026"/>
    <Float64 name="der(state[28])" valueReference="6027" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[28]" unit="rad/s" derivative="2027"/>
    <Float64 name="der(state[29])" valueReference="6028" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[29]" unit="rad/s" derivative="2028"/>
    <Float64 name="der(state[30])" valueReference="6029" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[30]" unit="rad/s" derivative="2029"/>
    <Float64 name="der(state[31])" valueReference="6030" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[31]" unit="m/s2" derivative="2030"/>
    <Float64 name="der(state[32])" valueReference="6031" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[32]" unit="m/s2" derivative="2031"/>
    <Float64 name="der(state[33])" valueReference="6032" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[33]" unit="m/s2" derivative="2032"/>
    <Float64 name="der(state[34])" valueReference="6033" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[34]" unit="rad/s2" derivative="2033"/>
    <Float64 name="der(state[35])" valueReference="6034" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[35]" unit="rad/s2" derivative="2034"/>
    <Float64 name="der(state[36])" valueReference="6035" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[36]" unit="rad/s2" derivative="2035"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2000"/>
    <Output valueReference="2001"/>
    <Output valueReference="2002"/>
    <Output valueReference="2003"/>
    <Output valueReference="2004"/>
    <Output valueReference="2005"/>
    <Output valueReference="2006"/>
    <Output valueReference="2007"/>
    <Output valueReference="2008"/>
    <Output valueReference="2009"/>
    <Output valueReference="2010"/>
    <Output valueReference="2011"/>
    <Output valueReference="2012"/>
    <Output valueReference="2013"/>
    <Output valueReference="2014"/>
    <Output valueReference="2015"/>
    <Output valueReference="2016"/>
    <Output valueReference="2017"/>
    <Output valueReference="2018"/>
    <Output valueReference="2019"/>
    <Output valueReference="2020"/>
    <Output valueReference="2021"/>
    <Output valueReference="2022"/>
    <Output valueReference="2023"/>
    <Output valueReference="2024"/>
    <Output valueReference="2025"/>
    <Output valueReference="2026"/>
    <Output valueReference="2027"/>
    <Output valueReference="2028"/>
    <Output valueReference="2029"/>
    <Output valueReference="2030"/>
    <Output valueReference="2031"/>
    <Output valueReference="2032"/>
    <Output valueReference="2033"/>
    <Output valueReference="2034"/>
    <Output valueReference="2035"/>
    <Output valueReference="3000"/>
    <Output valueReference="3001"/>
    <Output valueReference="3002"/>
    <Output valueReference="3003"/>
    <Output valueReference="3004"/>
    <Output valueReference="3005"/>
    <Output valueReference="3006"/>
    <Output valueReference="3007"/>
    <Output valueReference="3008"/>
    <Output valueReference="3009"/>
    <Output valueReference="3010"/>
    <Output valueReference="3011"/>
    <Output valueReference="3012"/>
    <Output valueReference="3013"/>
    <Output valueReference="3014"/>
    <Output valueReference="3015"/>
    <Output valueReference="3016"/>
    <Output valueReference="3017"/>
    <Output valueReference="3018"/>
    <Output valueReference="3019"/>
    <Output valueReference="3020"/>
    <Output valueReference="3021"/>
    <Output valueReference="3022"/>
    <Output valueReference="3023"/>
    <Output valueReference="4000"/>
    <Output valueReference="4001"/>
    <Output valueReference="4002"/>
    <Output valueReference="4003"/>
    <Output valueReference="4004"/>
    <Output valueReference="4005"/>
    <Output valueReference="4006"/>
    <Output valueReference="4007"/>
    <Output valueReference="4008"/>
    <Output valueReference="4009"/>
    <Output valueReference="4010"/>
    <Output valueReference="4011"/>
    <Output valueReference="4012"/>
    <Output valueReference="4013"/>
    <Output valueReference="4014"/>
    <Output valueReference="4015"/>
    <Output valueReference="4016"/>
    <Output valueReference="4017"/>
    <Output valueReference="4018"/>
    <Output valueReference="4019"/>
    <Output valueReference="4020"/>
    <Output valueReference="4021"/>
    <Output valueReference="4022"/>
    <Output valueReference="4023"/>
    <ContinuousStateDerivative valueReference="6000"/>
    <ContinuousStateDerivative valueReference="6001"/>
    <ContinuousStateDerivative valueReference="6002"/>
    <ContinuousStateDerivative valueReference="6003"/>
    <ContinuousStateDerivative valueReference="6004"/>
    <ContinuousStateDerivative valueReference="6005"/>
    <ContinuousStateDerivative valueReference="6006"/>
    <ContinuousStateDerivative valueReference="6007"/>
    <ContinuousStateDerivative valueReference="6008"/>
    <ContinuousStateDerivative valueReference="6009"/>
    <ContinuousStateDerivative valueReference="6010"/>
    <ContinuousStateDerivative valueReference="6011"/>
    <ContinuousStateDerivative valueReference="6012"/>
    <ContinuousStateDerivative valueReference="6013"/>
    <ContinuousStateDerivative valueReference="6014"/>
    <ContinuousStateDerivative valueReference="6015"/>
    <ContinuousStateDerivative valueReference="6016"/>
    <ContinuousStateDerivative valueReference="6017"/>
    <ContinuousStateDerivative valueReference="6018"/>
    <ContinuousStateDerivative valueReference="6019"/>
    <ContinuousStateDerivative valueReference="6020"/>
    <ContinuousStateDerivative valueReference="6021"/>
    <ContinuousStateDerivative valueReference="6022"/>
    <ContinuousStateDerivative valueReference="6023"/>
    <ContinuousStateDerivative valueReference="6024"/>
    <ContinuousStateDerivative valueReference="6025"/>
    <ContinuousStateDerivative valueReference="6026"/>
    <ContinuousStateDerivative valueReference="6027"/>
    <ContinuousStateDerivative valueReference="6028"/>
    <ContinuousStateDerivative valueReference="6029"/>
    <ContinuousStateDerivative valueReference="6030"/>
    <ContinuousStateDerivative valueReference="6031"/>
    <ContinuousStateDerivative valueReference="6032"/>
    <ContinuousStateDerivative valueReference="6033"/>
    <ContinuousStateDerivative valueReference="6034"/>
    <ContinuousStateDerivative valueReference="6035"/>
    <InitialUnknown valueReference="2000"/>
    <InitialUnknown valueReference="2001"/>
    <InitialUnknown valueReference="2002"/>
    <InitialUnknown valueReference="2003"/>
    <InitialUnknown valueReference="2004"/>
    <InitialUnknown valueReference="2005"/>
    <InitialUnknown valueReference="2006"/>
    <InitialUnknown valueReference="2007"/>
    <InitialUnknown valueReference="2008"/>
    <InitialUnknown valueReference="2009"/>
    <InitialUnknown valueReference="2010"/>
    <InitialUnknown valueReference="2011"/>
    <InitialUnknown valueReference="2012"/>
    <InitialUnknown valueReference="2013"/>
    <InitialUnknown valueReference="2014"/>
    <InitialUnknown valueReference="2015"/>
    <InitialUnknown valueReference="2016"/>
    <InitialUnknown valueReference="2017"/>
    <InitialUnknown valueReference="2018"/>
    <InitialUnknown valueReference="2019"/>
    <InitialUnknown valueReference="2020"/>
    <InitialUnknown valueReference="2021"/>
    <InitialUnknown valueReference="2022"/>
    <InitialUnknown valueReference="2023"/>
    <InitialUnknown valueReference="2024"/>
    <InitialUnknown valueReference="2025"/>
    <InitialUnknown valueReference="2026"/>
    <InitialUnknown valueReference="2027"/>
    <InitialUnknown valueReference="2028"/>
    <InitialUnknown valueReference="2029"/>
    <InitialUnknown valueReference="2030"/>
    <InitialUnknown valueReference="2031"/>
    <InitialUnknown valueReference="2032"/>
    <InitialUnknown valueReference="2033"/>
    <InitialUnknown valueReference="2034"/>
    <InitialUnknown valueReference="2035"/>
    <InitialUnknown valueReference="3000"/>
    <InitialUnknown valueReference="3001"/>
    <InitialUnknown valueReference="3002"/>
    <InitialUnknown valueReference="3003"/>
    <InitialUnknown valueReference="3004"/>
    <InitialUnknown valueReference="3005"/>
    <InitialUnknown valueReference="3006"/>
    <InitialUnknown valueReference="3007"/>
    <InitialUnknown valueReference="3008"/>
    <InitialUnknown valueReference="3009"/>
    <InitialUnknown valueReference="3010"/>
    <InitialUnknown valueReference="3011"/>
    <InitialUnknown valueReference="3012"/>
    <InitialUnknown valueReference="3013"/>
    <InitialUnknown valueReference="3014"/>
    <InitialUnknown valueReference="3015"/>
    <InitialUnknown valueReference="3016"/>
    <InitialUnknown valueReference="3017"/>
    <InitialUnknown valueReference="3018"/>
    <InitialUnknown valueReference="3019"/>
    <InitialUnknown valueReference="3020"/>
    <InitialUnknown valueReference="3021"/>
    <InitialUnknown valueReference="3022"/>
    <InitialUnknown valueReference="3023"/>
    <InitialUnknown valueReference="4000"/>
    <InitialUnknown valueReference="4001"/>
    <InitialUnknown valueReference="4002"/>
    <InitialUnknown valueReference="4003"/>
    <InitialUnknown valueReference="4004"/>
    <InitialUnknown valueReference="4005"/>
    <InitialUnknown valueReference="4006"/>
    <InitialUnknown valueReference="4007"/>
    <InitialUnknown valueReference="4008"/>
    <InitialUnknown valueReference="4009"/>
    <InitialUnknown valueReference="4010"/>
    <InitialUnknown valueReference="4011"/>
    <InitialUnknown valueReference="4012"/>
    <InitialUnknown valueReference="4013"/>
    <InitialUnknown valueReference="4014"/>
    <InitialUnknown valueReference="4015"/>
    <InitialUnknown valueReference="4016"/>
    <InitialUnknown valueReference="4017"/>
    <InitialUnknown valueReference="4018"/>
    <InitialUnknown valueReference="4019"/>
    <InitialUnknown valueReference="4020"/>
    <InitialUnknown valueReference="4021"/>
    <InitialUnknown valueReference="4022"/>
    <InitialUnknown valueReference="4023"/>
    <InitialUnknown valueReference="6000"/>
    <InitialUnknown valueReference="6001"/>
    <InitialUnknown valueReference="6002"/>
    <InitialUnknown valueReference="6003"/>
    <InitialUnknown valueReference="6004"/>
    <InitialUnknown valueReference="6005"/>
    <InitialUnknown valueReference="6006"/>
    <InitialUnknown valueReference="6007"/>
    <InitialUnknown valueReference="6008"/>
    <InitialUnknown valueReference="6009"/>
    <InitialUnknown valueReference="6010"/>
    <InitialUnknown valueReference="6011"/>
    <InitialUnknown valueReference="6012"/>
    <InitialUnknown valueReference="6013"/>
    <InitialUnknown valueReference="6014"/>
    <InitialUnknown valueReference="6015"/>
    <InitialUnknown valueReference="6016"/>
    <InitialUnknown valueReference="6017"/>
    <InitialUnknown valueReference="6018"/>
    <InitialUnknown valueReference="6019"/>
    <InitialUnknown valueReference="6020"/>
    <InitialUnknown valueReference="6021"/>
    <InitialUnknown valueReference="6022"/>
    <InitialUnknown valueReference="6023"/>
    <InitialUnknown valueReference="6024"/>
    <InitialUnknown valueReference="6025"/>
    <InitialUnknown valueReference="6026"/>
    <InitialUnknown valueReference="6027"/>
    <InitialUnknown valueReference="6028"/>
    <InitialUnknown valueReference="6029"/>
    <InitialUnknown valueReference="6030"/>
    <InitialUnknown valueReference="6031"/>
    <InitialUnknown valueReference="6032"/>
    <InitialUnknown valueReference="6033"/>
    <InitialUnknown valueReference="6034"/>
    <InitialUnknown valueReference="6035"/>
  </ModelStructure>
</fmiModelDescription>
