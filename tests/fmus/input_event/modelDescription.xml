<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="input_event"
  description="a timer x' = 1 reset to 0 whenever u crosses threshold; the event indicator u - threshold depends on the input only (cicada's test FMU)"
  generationTool="cicada tests/fmus" guid="{c1cada00-1e7e-4f0e-8d2b-000000000003}"
  numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="input_event" completedIntegratorStepNotNeeded="true"/>
  <DefaultExperiment startTime="0" stopTime="4"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="x" valueReference="1" causality="output" variability="continuous" initial="calculated" description="time since the last crossing"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="2" causality="local" variability="continuous" initial="calculated"><Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="3" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="threshold" valueReference="4" causality="parameter" variability="fixed" initial="exact"><Real start="0.5"/></ScalarVariable>
    <ScalarVariable name="crossings" valueReference="5" causality="output" variability="discrete" initial="calculated" description="events in which u had crossed threshold"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="6" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="3" dependencies=""/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
