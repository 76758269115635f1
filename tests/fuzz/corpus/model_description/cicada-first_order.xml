<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="first_order"
  description="x' = -k x + u, y = x, reset to x0 when x falls to x_low (cicada's test FMU)"
  generationTool="cicada tests/fmus" guid="{c1cada00-f1a5-4f0e-8d2b-000000000001}"
  numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="first_order"/>
  <CoSimulation modelIdentifier="first_order" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Rate"><Real unit="1/s" min="0"/></SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="calculated" description="the state x"><Real/></ScalarVariable>
    <ScalarVariable name="der(y)" valueReference="2" causality="local" variability="continuous" initial="calculated"><Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="3" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="rate"><Real start="1" max="100" declaredType="Rate"/></ScalarVariable>
    <ScalarVariable name="x0" valueReference="5" causality="parameter" variability="fixed" initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="x_low" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="reset threshold; 0: never"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="resets" valueReference="7" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="fail_at" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="a step reaching this time fails"><Real start="1e300"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="8"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="8"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
