<?xml version="1.0" encoding="UTF-8"?>
<!-- The CSTR of plugins/plants/cstr as an FMU (tests/fmus/cstr/cstr.c). Written by hand; the
     variables' order fixes the 1-based indices that <ModelStructure> uses. -->
<fmiModelDescription fmiVersion="2.0" modelName="cstr"
  description="exothermic CSTR, thesis eqs. 179-180, Table 19 (cicada's test FMU)"
  generationTool="cicada tests/fmus" guid="{c1cada00-c57a-4f0e-8d2b-000000000002}"
  numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="cstr" completedIntegratorStepNotNeeded="true"/>
  <CoSimulation modelIdentifier="cstr" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="J/(g K)"/>
    <Unit name="J/(mol K)"/>
    <Unit name="J/(s K)"/>
    <Unit name="J/mol"/>
    <Unit name="K"/>
    <Unit name="g/l"/>
    <Unit name="l"/>
    <Unit name="l/(s mol)"/>
    <Unit name="l/s"/>
    <Unit name="mol/l"/>
    <Unit name="s"/>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="100" stepSize="0.5"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="cA" valueReference="1" causality="output" variability="continuous" initial="calculated" description="concentration of A in the reactor (a state)"><Real unit="mol/l"/></ScalarVariable>
    <ScalarVariable name="T" valueReference="2" causality="output" variability="continuous" initial="calculated" description="reactor temperature (a state)"><Real unit="K"/></ScalarVariable>
    <ScalarVariable name="der(cA)" valueReference="3" causality="local" variability="continuous" initial="calculated"><Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="der(T)" valueReference="4" causality="local" variability="continuous" initial="calculated"><Real derivative="3"/></ScalarVariable>
    <ScalarVariable name="Tj" valueReference="5" causality="input" variability="continuous" description="coolant (jacket) temperature"><Real unit="K" start="218.778"/></ScalarVariable>
    <ScalarVariable name="F" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="feed flow rate (Table 19)"><Real unit="l/s" start="20.0" min="1e-12" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="V" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="reactor volume (Table 19)"><Real unit="l" start="100.0" min="1e-12" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="UA" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="jacket heat-transfer coefficient times area (Table 19)"><Real unit="J/(s K)" start="20000.0" min="1e-12" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="rho" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="density of the mixture (Table 19)"><Real unit="g/l" start="1000.0" min="1e-12" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="cp" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="heat capacity of the mixture (Table 19)"><Real unit="J/(g K)" start="4.2" min="1e-12" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="dH" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="negative reaction enthalpy (-dH)_R (Table 19)"><Real unit="J/mol" start="596619.0" min="0" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="k0" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="frequency factor (Table 19)"><Real unit="l/(s mol)" start="685000000000.0" min="1e-300" max="1e+300"/></ScalarVariable>
    <ScalarVariable name="E" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="activation energy (Table 19)"><Real unit="J/mol" start="76543.704" min="1e-12" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="R" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="gas constant"><Real unit="J/(mol K)" start="8.314" min="1e-12" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="T_in" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="inlet temperature (Table 19)"><Real unit="K" start="275.0" min="1e-12" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="cA_in" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="inlet concentration of A (Table 19)"><Real unit="mol/l" start="1.0" min="0" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="cA0" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="initial concentration"><Real unit="mol/l" start="0.1" min="0" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="T0" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="initial temperature; used only when steady_start is false"><Real unit="K" start="367.449" min="1e-12" max="1000000000000.0"/></ScalarVariable>
    <ScalarVariable name="rk4_step" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="co-simulation: the internal RK4 step (a doStep of h takes ceil(h / rk4_step) equal sub-steps)"><Real unit="s" start="0.01" min="1e-09" max="1000000000.0"/></ScalarVariable>
    <ScalarVariable name="steady_start" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="start at the steady state with concentration cA0 (T0 from the mass balance); false: at (cA0, T0)"><Boolean start="true"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="4" dependencies="2 3"/>
      <Unknown index="5" dependencies="2 3 6"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
