<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Faulty"
  guid="{6b1e0c3a-4f2d-4c8e-9a71-d05b3e8f2a94}"
  description="Test model: dx/dt = u; fails, diverges or crashes on demand"
  generationTool="fmrac-cosim plant_models" variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange modelIdentifier="Faulty" completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation modelIdentifier="Faulty" canHandleVariableCommunicationStepSize="true"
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

  <DefaultExperiment startTime="0" stopTime="1"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous" description="Input">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" initial="exact" description="State, x' = u">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="der(x)" valueReference="3" causality="local" variability="continuous">
      <Real derivative="3"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="fail_at" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="0 none, 1 initialisation Error, 2 NaN derivative, 3 terminate (CS: doStep Discard), 4 setting u returns Error, 5/6/7 derivative Discard/Error/Fatal">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="fail_time" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="When the failure or crash happens">
      <Real unit="s" start="0.5"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="crash" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="0 none, 1 segfault, 2 abort, 3 hang (endless loop), in the derivative call at fail_time">
      <Integer start="0"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3"/>
    </Outputs>
    <Derivatives>
      <Unknown index="4"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
