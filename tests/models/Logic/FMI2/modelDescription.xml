<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Logic"
  guid="{5b0c7c1e-2f7e-4c36-9a4f-6f3f1f0e2a11}"
  description="Test model: Integer and Boolean inputs and outputs; dx/dt = n while enable"
  generationTool="fmrac-cosim plant_models" variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange modelIdentifier="Logic" completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation modelIdentifier="Logic" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </CoSimulation>

  <LogCategories>
    <Category name="logEvents" description="Time and state events"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="1"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous">
      <Real/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="x" valueReference="1" causality="output" variability="continuous" initial="exact" description="State">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="der(x)" valueReference="2" causality="local" variability="continuous">
      <Real derivative="2"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="n" valueReference="3" causality="input" variability="discrete" description="Rate while enabled">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="enable" valueReference="4" causality="input" variability="discrete" description="Integrate while true">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="twice" valueReference="5" causality="output" variability="discrete" description="2 n">
      <Integer/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="disabled" valueReference="6" causality="output" variability="discrete" description="not enable">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="6" dependencies="4"/>
      <Unknown index="7" dependencies="5"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3" dependencies="4 5"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3" dependencies="4 5"/>
      <Unknown index="6" dependencies="4"/>
      <Unknown index="7" dependencies="5"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
