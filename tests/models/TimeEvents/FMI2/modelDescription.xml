<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="TimeEvents"
  guid="{1fd86c25-c546-41ba-855a-2c93c4b20b6b}"
  description="Test model: dx/dt = k, k incremented by 1 at every time event t_n = n period"
  generationTool="fmrac-cosim plant_models" variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange modelIdentifier="TimeEvents" completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation modelIdentifier="TimeEvents" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Time and state events"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="1" tolerance="1e-8"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="x" valueReference="1" causality="output" variability="continuous" initial="exact" description="State, piecewise linear">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="der(x)" valueReference="2" causality="local" variability="continuous" description="der(x) = k">
      <Real derivative="2"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="k" valueReference="3" causality="output" variability="discrete" initial="calculated" description="Number of time events so far">
      <Integer/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="period" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Time between events (t_n = n period, n >= 1)">
      <Real unit="s" start="0.3"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
