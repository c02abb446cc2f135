<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Lag"
  guid="{9d3a2f64-7c1b-4e0a-b5d8-3e6f2a1c9b70}"
  description="Test model: first-order lag dy/dt = (u - y) / T; Co-Simulation only, no optional functions"
  generationTool="fmrac-cosim plant_models" variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation modelIdentifier="Lag" canHandleVariableCommunicationStepSize="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Time and state events"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="2"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous" description="Input">
      <Real unit="V" start="1"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="exact" description="Output (state)">
      <Real unit="V" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="der(y)" valueReference="3" causality="local" variability="continuous">
      <Real derivative="3"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="T" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Time constant">
      <Real unit="s" start="0.5"/>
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
