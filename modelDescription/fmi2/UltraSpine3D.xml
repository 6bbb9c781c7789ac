<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="UltraSpine3D" guid="{5b1d6c2e-8f0a-4d3b-9a51-3d0000000003}" description="ULTRA Spine tensegrity robot, spatial: three moving vertebrae on 24 cables; inputs are the cables' rest lengths" author="UltraSpine" version="0.1.0" license="MIT" generationTool="ultraspine xtask" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="UltraSpine3D" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="UltraSpine3D" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <!-- index 1 -->
    <ScalarVariable name="stiffness" valueReference="1" causality="parameter" variability="tunable" initial="exact" description="Cable stiffness k">
      <Real unit="N/m" start="2000.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="damping" valueReference="2" causality="parameter" variability="tunable" initial="exact" description="Cable damping c">
      <Real unit="N.s/m" start="100.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="gravity" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration along -z">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="node_mass" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Mass of every node">
      <Real unit="kg" start="0.03408"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="internal_step" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Fixed internal integration step h (&gt;= 1e-9 s); a communication step that is not a whole number of h ends at the grid point t0 + n h nearest its end (a Warning is logged once per run)">
      <Real unit="s" start="0.0001"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="variant" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Cable law: 0 physical, 1 legacy (acc2017)">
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
      <Real unit="m" start="0.09749999999999999"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="rest_length[4]" valueReference="1003" causality="input" variability="continuous" description="Rest length of cable 4">
      <Real unit="m" start="0.09749999999999999"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="rest_length[5]" valueReference="1004" causality="input" variability="continuous" description="Rest length of cable 5">
      <Real unit="m" start="0.17848760330758345"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="rest_length[6]" valueReference="1005" causality="input" variability="continuous" description="Rest length of cable 6">
      <Real unit="m" start="0.17848760330758345"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="rest_length[7]" valueReference="1006" causality="input" variability="continuous" description="Rest length of cable 7">
      <Real unit="m" start="0.17848760330758345"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="rest_length[8]" valueReference="1007" causality="input" variability="continuous" description="Rest length of cable 8">
      <Real unit="m" start="0.17848760330758345"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="rest_length[9]" valueReference="1008" causality="input" variability="continuous" description="Rest length of cable 9">
      <Real unit="m" start="0.09749999999999999"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="rest_length[10]" valueReference="1009" causality="input" variability="continuous" description="Rest length of cable 10">
      <Real unit="m" start="0.09749999999999999"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="rest_length[11]" valueReference="1010" causality="input" variability="continuous" description="Rest length of cable 11">
      <Real unit="m" start="0.09750000000000003"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="rest_length[12]" valueReference="1011" causality="input" variability="continuous" description="Rest length of cable 12">
      <Real unit="m" start="0.09750000000000003"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="rest_length[13]" valueReference="1012" causality="input" variability="continuous" description="Rest length of cable 13">
      <Real unit="m" start="0.17928327262647825"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="rest_length[14]" valueReference="1013" causality="input" variability="continuous" description="Rest length of cable 14">
      <Real unit="m" start="0.17928327262647825"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="rest_length[15]" valueReference="1014" causality="input" variability="continuous" description="Rest length of cable 15">
      <Real unit="m" start="0.17928327262647825"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="rest_length[16]" valueReference="1015" causality="input" variability="continuous" description="Rest length of cable 16">
      <Real unit="m" start="0.17928327262647825"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="rest_length[17]" valueReference="1016" causality="input" variability="continuous" description="Rest length of cable 17">
      <Real unit="m" start="0.09750000000000003"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="rest_length[18]" valueReference="1017" causality="input" variability="continuous" description="Rest length of cable 18">
      <Real unit="m" start="0.09750000000000003"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="rest_length[19]" valueReference="1018" causality="input" variability="continuous" description="Rest length of cable 19">
      <Real unit="m" start="0.09750000000000003"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="rest_length[20]" valueReference="1019" causality="input" variability="continuous" description="Rest length of cable 20">
      <Real unit="m" start="0.09750000000000003"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="rest_length[21]" valueReference="1020" causality="input" variability="continuous" description="Rest length of cable 21">
      <Real unit="m" start="0.18007894194537305"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="rest_length[22]" valueReference="1021" causality="input" variability="continuous" description="Rest length of cable 22">
      <Real unit="m" start="0.18007894194537305"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="rest_length[23]" valueReference="1022" causality="input" variability="continuous" description="Rest length of cable 23">
      <Real unit="m" start="0.18007894194537305"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="rest_length[24]" valueReference="1023" causality="input" variability="continuous" description="Rest length of cable 24">
      <Real unit="m" start="0.18007894194537305"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="state[1]" valueReference="2000" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 x">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="state[2]" valueReference="2001" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 y">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="state[3]" valueReference="2002" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 z">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="state[4]" valueReference="2003" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 T">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="state[5]" valueReference="2004" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 G">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="state[6]" valueReference="2005" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 P">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="state[7]" valueReference="2006" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dx/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="state[8]" valueReference="2007" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dy/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="state[9]" valueReference="2008" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dz/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="state[10]" valueReference="2009" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dT/dt">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="state[11]" valueReference="2010" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dG/dt">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="state[12]" valueReference="2011" causality="output" variability="continuous" initial="calculated" description="State: vertebra 1 dP/dt">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="state[13]" valueReference="2012" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 x">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="state[14]" valueReference="2013" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 y">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="state[15]" valueReference="2014" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 z">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="state[16]" valueReference="2015" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 T">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="state[17]" valueReference="2016" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 G">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="state[18]" valueReference="2017" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 P">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="state[19]" valueReference="2018" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dx/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="state[20]" valueReference="2019" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dy/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="state[21]" valueReference="2020" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dz/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="state[22]" valueReference="2021" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dT/dt">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="state[23]" valueReference="2022" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dG/dt">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="state[24]" valueReference="2023" causality="output" variability="continuous" initial="calculated" description="State: vertebra 2 dP/dt">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="state[25]" valueReference="2024" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 x">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="state[26]" valueReference="2025" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 y">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="state[27]" valueReference="2026" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 z">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="state[28]" valueReference="2027" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 T">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="state[29]" valueReference="2028" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 G">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="state[30]" valueReference="2029" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 P">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="state[31]" valueReference="2030" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dx/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="state[32]" valueReference="2031" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dy/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="state[33]" valueReference="2032" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dz/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="state[34]" valueReference="2033" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dT/dt">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="state[35]" valueReference="2034" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dG/dt">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="state[36]" valueReference="2035" causality="output" variability="continuous" initial="calculated" description="State: vertebra 3 dP/dt">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="tension[1]" valueReference="3000" causality="output" variability="continuous" initial="calculated" description="Tension of cable 1">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="tension[2]" valueReference="3001" causality="output" variability="continuous" initial="calculated" description="Tension of cable 2">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="tension[3]" valueReference="3002" causality="output" variability="continuous" initial="calculated" description="Tension of cable 3">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="tension[4]" valueReference="3003" causality="output" variability="continuous" initial="calculated" description="Tension of cable 4">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="tension[5]" valueReference="3004" causality="output" variability="continuous" initial="calculated" description="Tension of cable 5">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="tension[6]" valueReference="3005" causality="output" variability="continuous" initial="calculated" description="Tension of cable 6">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="tension[7]" valueReference="3006" causality="output" variability="continuous" initial="calculated" description="Tension of cable 7">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="tension[8]" valueReference="3007" causality="output" variability="continuous" initial="calculated" description="Tension of cable 8">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="tension[9]" valueReference="3008" causality="output" variability="continuous" initial="calculated" description="Tension of cable 9">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="tension[10]" valueReference="3009" causality="output" variability="continuous" initial="calculated" description="Tension of cable 10">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="tension[11]" valueReference="3010" causality="output" variability="continuous" initial="calculated" description="Tension of cable 11">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="tension[12]" valueReference="3011" causality="output" variability="continuous" initial="calculated" description="Tension of cable 12">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="tension[13]" valueReference="3012" causality="output" variability="continuous" initial="calculated" description="Tension of cable 13">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="tension[14]" valueReference="3013" causality="output" variability="continuous" initial="calculated" description="Tension of cable 14">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="tension[15]" valueReference="3014" causality="output" variability="continuous" initial="calculated" description="Tension of cable 15">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="tension[16]" valueReference="3015" causality="output" variability="continuous" initial="calculated" description="Tension of cable 16">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="tension[17]" valueReference="3016" causality="output" variability="continuous" initial="calculated" description="Tension of cable 17">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="tension[18]" valueReference="3017" causality="output" variability="continuous" initial="calculated" description="Tension of cable 18">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="tension[19]" valueReference="3018" causality="output" variability="continuous" initial="calculated" description="Tension of cable 19">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="tension[20]" valueReference="3019" causality="output" variability="continuous" initial="calculated" description="Tension of cable 20">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="tension[21]" valueReference="3020" causality="output" variability="continuous" initial="calculated" description="Tension of cable 21">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="tension[22]" valueReference="3021" causality="output" variability="continuous" initial="calculated" description="Tension of cable 22">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="tension[23]" valueReference="3022" causality="output" variability="continuous" initial="calculated" description="Tension of cable 23">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="tension[24]" valueReference="3023" causality="output" variability="continuous" initial="calculated" description="Tension of cable 24">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="cable_length[1]" valueReference="4000" causality="output" variability="continuous" initial="calculated" description="Length of cable 1">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="cable_length[2]" valueReference="4001" causality="output" variability="continuous" initial="calculated" description="Length of cable 2">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="cable_length[3]" valueReference="4002" causality="output" variability="continuous" initial="calculated" description="Length of cable 3">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="cable_length[4]" valueReference="4003" causality="output" variability="continuous" initial="calculated" description="Length of cable 4">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="cable_length[5]" valueReference="4004" causality="output" variability="continuous" initial="calculated" description="Length of cable 5">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="cable_length[6]" valueReference="4005" causality="output" variability="continuous" initial="calculated" description="Length of cable 6">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="cable_length[7]" valueReference="4006" causality="output" variability="continuous" initial="calculated" description="Length of cable 7">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="cable_length[8]" valueReference="4007" causality="output" variability="continuous" initial="calculated" description="Length of cable 8">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="cable_length[9]" valueReference="4008" causality="output" variability="continuous" initial="calculated" description="Length of cable 9">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="cable_length[10]" valueReference="4009" causality="output" variability="continuous" initial="calculated" description="Length of cable 10">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="cable_length[11]" valueReference="4010" causality="output" variability="continuous" initial="calculated" description="Length of cable 11">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="cable_length[12]" valueReference="4011" causality="output" variability="continuous" initial="calculated" description="Length of cable 12">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="cable_length[13]" valueReference="4012" causality="output" variability="continuous" initial="calculated" description="Length of cable 13">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="cable_length[14]" valueReference="4013" causality="output" variability="continuous" initial="calculated" description="Length of cable 14">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="cable_length[15]" valueReference="4014" causality="output" variability="continuous" initial="calculated" description="Length of cable 15">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 110 -->
    <ScalarVariable name="cable_length[16]" valueReference="4015" causality="output" variability="continuous" initial="calculated" description="Length of cable 16">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 111 -->
    <ScalarVariable name="cable_length[17]" valueReference="4016" causality="output" variability="continuous" initial="calculated" description="Length of cable 17">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 112 -->
    <ScalarVariable name="cable_length[18]" valueReference="4017" causality="output" variability="continuous" initial="calculated" description="Length of cable 18">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 113 -->
    <ScalarVariable name="cable_length[19]" valueReference="4018" causality="output" variability="continuous" initial="calculated" description="Length of cable 19">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 114 -->
    <ScalarVariable name="cable_length[20]" valueReference="4019" causality="output" variability="continuous" initial="calculated" description="Length of cable 20">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 115 -->
    <ScalarVariable name="cable_length[21]" valueReference="4020" causality="output" variability="continuous" initial="calculated" description="Length of cable 21">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 116 -->
    <ScalarVariable name="cable_length[22]" valueReference="4021" causality="output" variability="continuous" initial="calculated" description="Length of cable 22">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 117 -->
    <ScalarVariable name="cable_length[23]" valueReference="4022" causality="output" variability="continuous" initial="calculated" description="Length of cable 23">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 118 -->
    <ScalarVariable name="cable_length[24]" valueReference="4023" causality="output" variability="continuous" initial="calculated" description="Length of cable 24">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 119 -->
    <ScalarVariable name="initial_state[1]" valueReference="5000" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 x">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 120 -->
    <ScalarVariable name="initial_state[2]" valueReference="5001" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 y">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 121 -->
    <ScalarVariable name="initial_state[3]" valueReference="5002" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 z">
      <Real unit="m" start="0.1"/>
    </ScalarVariable>
    <!-- index 122 -->
    <ScalarVariable name="initial_state[4]" valueReference="5003" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 T">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 123 -->
    <ScalarVariable name="initial_state[5]" valueReference="5004" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 G">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 124 -->
    <ScalarVariable name="initial_state[6]" valueReference="5005" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 P">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 125 -->
    <ScalarVariable name="initial_state[7]" valueReference="5006" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dx/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 126 -->
    <ScalarVariable name="initial_state[8]" valueReference="5007" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dy/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 127 -->
    <ScalarVariable name="initial_state[9]" valueReference="5008" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dz/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 128 -->
    <ScalarVariable name="initial_state[10]" valueReference="5009" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dT/dt">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 129 -->
    <ScalarVariable name="initial_state[11]" valueReference="5010" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dG/dt">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 130 -->
    <ScalarVariable name="initial_state[12]" valueReference="5011" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 1 dP/dt">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 131 -->
    <ScalarVariable name="initial_state[13]" valueReference="5012" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 x">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 132 -->
    <ScalarVariable name="initial_state[14]" valueReference="5013" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 y">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 133 -->
    <ScalarVariable name="initial_state[15]" valueReference="5014" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 z">
      <Real unit="m" start="0.2"/>
    </ScalarVariable>
    <!-- index 134 -->
    <ScalarVariable name="initial_state[16]" valueReference="5015" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 T">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 135 -->
    <ScalarVariable name="initial_state[17]" valueReference="5016" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 G">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 136 -->
    <ScalarVariable name="initial_state[18]" valueReference="5017" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 P">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 137 -->
    <ScalarVariable name="initial_state[19]" valueReference="5018" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dx/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 138 -->
    <ScalarVariable name="initial_state[20]" valueReference="5019" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dy/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 139 -->
    <ScalarVariable name="initial_state[21]" valueReference="5020" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dz/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 140 -->
    <ScalarVariable name="initial_state[22]" valueReference="5021" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dT/dt">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 141 -->
    <ScalarVariable name="initial_state[23]" valueReference="5022" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dG/dt">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 142 -->
    <ScalarVariable name="initial_state[24]" valueReference="5023" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 2 dP/dt">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 143 -->
    <ScalarVariable name="initial_state[25]" valueReference="5024" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 x">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 144 -->
    <ScalarVariable name="initial_state[26]" valueReference="5025" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 y">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 145 -->
    <ScalarVariable name="initial_state[27]" valueReference="5026" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 z">
      <Real unit="m" start="0.30000000000000004"/>
    </ScalarVariable>
    <!-- index 146 -->
    <ScalarVariable name="initial_state[28]" valueReference="5027" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 T">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 147 -->
    <ScalarVariable name="initial_state[29]" valueReference="5028" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 G">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 148 -->
    <ScalarVariable name="initial_state[30]" valueReference="5029" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 P">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 149 -->
    <ScalarVariable name="initial_state[31]" valueReference="5030" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dx/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 150 -->
    <ScalarVariable name="initial_state[32]" valueReference="5031" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dy/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 151 -->
    <ScalarVariable name="initial_state[33]" valueReference="5032" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dz/dt">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 152 -->
    <ScalarVariable name="initial_state[34]" valueReference="5033" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dT/dt">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 153 -->
    <ScalarVariable name="initial_state[35]" valueReference="5034" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dG/dt">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 154 -->
    <ScalarVariable name="initial_state[36]" valueReference="5035" causality="parameter" variability="fixed" initial="exact" description="Initial state: vertebra 3 dP/dt">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 155 -->
    <ScalarVariable name="der(state[1])" valueReference="6000" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[1]">
      <Real unit="m/s" derivative="35"/>
    </ScalarVariable>
    <!-- index 156 -->
    <ScalarVariable name="der(state[2])" valueReference="6001" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[2]">
      <Real unit="m/s" derivative="36"/>
    </ScalarVariable>
    <!-- index 157 -->
    <ScalarVariable name="der(state[3])" valueReference="6002" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[3]">
      <Real unit="m/s" derivative="37"/>
    </ScalarVariable>
    <!-- index 158 -->
    <ScalarVariable name="der(state[4])" valueReference="6003" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[4]">
      <Real unit="rad/s" derivative="38"/>
    </ScalarVariable>
    <!-- index 159 -->
    <ScalarVariable name="der(state[5])" valueReference="6004" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[5]">
      <Real unit="rad/s" derivative="39"/>
    </ScalarVariable>
    <!-- index 160 -->
    <ScalarVariable name="der(state[6])" valueReference="6005" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[6]">
      <Real unit="rad/s" derivative="40"/>
    </ScalarVariable>
    <!-- index 161 -->
    <ScalarVariable name="der(state[7])" valueReference="6006" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[7]">
      <Real unit="m/s2" derivative="41"/>
    </ScalarVariable>
    <!-- index 162 -->
    <ScalarVariable name="der(state[8])" valueReference="6007" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[8]">
      <Real unit="m/s2" derivative="42"/>
    </ScalarVariable>
    <!-- index 163 -->
    <ScalarVariable name="der(state[9])" valueReference="6008" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[9]">
      <Real unit="m/s2" derivative="43"/>
    </ScalarVariable>
    <!-- index 164 -->
    <ScalarVariable name="der(state[10])" valueReference="6009" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[10]">
      <Real unit="rad/s2" derivative="44"/>
    </ScalarVariable>
    <!-- index 165 -->
    <ScalarVariable name="der(state[11])" valueReference="6010" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[11]">
      <Real unit="rad/s2" derivative="45"/>
    </ScalarVariable>
    <!-- index 166 -->
    <ScalarVariable name="der(state[12])" valueReference="6011" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[12]">
      <Real unit="rad/s2" derivative="46"/>
    </ScalarVariable>
    <!-- index 167 -->
    <ScalarVariable name="der(state[13])" valueReference="6012" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[13]">
      <Real unit="m/s" derivative="47"/>
    </ScalarVariable>
    <!-- index 168 -->
    <ScalarVariable name="der(state[14])" valueReference="6013" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[14]">
      <Real unit="m/s" derivative="48"/>
    </ScalarVariable>
    <!-- index 169 -->
    <ScalarVariable name="der(state[15])" valueReference="6014" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[15]">
      <Real unit="m/s" derivative="49"/>
    </ScalarVariable>
    <!-- index 170 -->
    <ScalarVariable name="der(state[16])" valueReference="6015" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[16]">
      <Real unit="rad/s" derivative="50"/>
    </ScalarVariable>
    <!-- index 171 -->
    <ScalarVariable name="der(state[17])" valueReference="6016" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[17]">
      <Real unit="rad/s" derivative="51"/>
    </ScalarVariable>
    <!-- index 172 -->
    <ScalarVariable name="der(state[18])" valueReference="6017" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[18]">
      <Real unit="rad/s" derivative="52"/>
    </ScalarVariable>
    <!-- index 173 -->
    <ScalarVariable name="der(state[19])" valueReference="6018" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[19]">
      <Real unit="m/s2" derivative="53"/>
    </ScalarVariable>
    <!-- index 174 -->
    <ScalarVariable name="der(state[20])" valueReference="6019" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[20]">
      <Real unit="m/s2" derivative="54"/>
    </ScalarVariable>
    <!-- index 175 -->
    <ScalarVariable name="der(state[21])" valueReference="6020" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[21]">
      <Real unit="m/s2" derivative="55"/>
    </ScalarVariable>
    <!-- index 176 -->
    <ScalarVariable name="der(state[22])" valueReference="6021" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[22]">
      <Real unit="rad/s2" derivative="56"/>
    </ScalarVariable>
    <!-- index 177 -->
    <ScalarVariable name="der(state[23])" valueReference="6022" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[23]">
      <Real unit="rad/s2" derivative="57"/>
    </ScalarVariable>
    <!-- index 178 -->
    <ScalarVariable name="der(state[24])" valueReference="6023" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[24]">
      <Real unit="rad/s2" derivative="58"/>
    </ScalarVariable>
    <!-- index 179 -->
    <ScalarVariable name="der(state[25])" valueReference="6024" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[25]">
      <Real unit="m/s" derivative="59"/>
    </ScalarVariable>
    <!-- index 180 -->
    <ScalarVariable name="der(state[26])" valueReference="6025" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[26]">
      <Real unit="m/s" derivative="60"/>
    </ScalarVariable>
    <!-- index 181 -->
    <ScalarVariable name="der(state[27])" valueReference="6026" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[27]">
      <Real unit="m/s" derivative="61"/>
    </ScalarVariable>
    <!-- index 182 -->
    <ScalarVariable name="der(state[28])" valueReference="6027" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[28]">
      <Real unit="rad/s" derivative="62"/>
    </ScalarVariable>
    <!-- index 183 -->
    <ScalarVariable name="der(state[29])" valueReference="6028" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[29]">
      <Real unit="rad/s" derivative="63"/>
    </ScalarVariable>
    <!-- index 184 -->
    <ScalarVariable name="der(state[30])" valueReference="6029" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[30]">
      <Real unit="rad/s" derivative="64"/>
    </ScalarVariable>
    <!-- index 185 -->
    <ScalarVariable name="der(state[31])" valueReference="6030" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[31]">
      <Real unit="m/s2" derivative="65"/>
    </ScalarVariable>
    <!-- index 186 -->
    <ScalarVariable name="der(state[32])" valueReference="6031" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[32]">
      <Real unit="m/s2" derivative="66"/>
    </ScalarVariable>
    <!-- index 187 -->
    <ScalarVariable name="der(state[33])" valueReference="6032" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[33]">
      <Real unit="m/s2" derivative="67"/>
    </ScalarVariable>
    <!-- index 188 -->
    <ScalarVariable name="der(state[34])" valueReference="6033" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[34]">
      <Real unit="rad/s2" derivative="68"/>
    </ScalarVariable>
    <!-- index 189 -->
    <ScalarVariable name="der(state[35])" valueReference="6034" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[35]">
      <Real unit="rad/s2" derivative="69"/>
    </ScalarVariable>
    <!-- index 190 -->
    <ScalarVariable name="der(state[36])" valueReference="6035" causality="local" variability="continuous" initial="calculated" description="Time derivative of state[36]">
      <Real unit="rad/s2" derivative="70"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="102"/>
      <Unknown index="103"/>
      <Unknown index="104"/>
      <Unknown index="105"/>
      <Unknown index="106"/>
      <Unknown index="107"/>
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
      <Unknown index="114"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
    </Outputs>
    <Derivatives>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="157"/>
      <Unknown index="158"/>
      <Unknown index="159"/>
      <Unknown index="160"/>
      <Unknown index="161"/>
      <Unknown index="162"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="171"/>
      <Unknown index="172"/>
      <Unknown index="173"/>
      <Unknown index="174"/>
      <Unknown index="175"/>
      <Unknown index="176"/>
      <Unknown index="177"/>
      <Unknown index="178"/>
      <Unknown index="179"/>
      <Unknown index="180"/>
      <Unknown index="181"/>
      <Unknown index="182"/>
      <Unknown index="183"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="188"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="102"/>
      <Unknown index="103"/>
      <Unknown index="104"/>
      <Unknown index="105"/>
      <Unknown index="106"/>
      <Unknown index="107"/>
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
      <Unknown index="114"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="157"/>
      <Unknown index="158"/>
      <Unknown index="159"/>
      <Unknown index="160"/>
      <Unknown index="161"/>
      <Unknown index="162"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="171"/>
      <Unknown index="172"/>
      <Unknown index="173"/>
      <Unknown index="174"/>
      <Unknown index="175"/>
      <Unknown index="176"/>
      <Unknown index="177"/>
      <Unknown index="178"/>
      <Unknown index="179"/>
      <Unknown index="180"/>
      <Unknown index="181"/>
      <Unknown index="182"/>
      <Unknown index="183"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="188"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
