<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BouncingBall"
  guid="{c0221bfc-b28a-49fd-9b03-d3f506fc5301}"
  description="Test model: a ball dropped from h0 bouncing with restitution e (state events)"
  generationTool="fmrac-cosim plant_models" variableNamingConvention="structured"
  numberOfEventIndicators="1">

  <ModelExchange modelIdentifier="BouncingBall" completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Time and state events"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-8"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="h" valueReference="1" causality="output" variability="continuous" initial="calculated" description="Height (state), h(0) = h0">
      <Real unit="m" reinit="true"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="der(h)" valueReference="2" causality="local" variability="continuous" description="der(h) = v">
      <Real unit="m/s" derivative="2"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="exact" description="Velocity (state)">
      <Real unit="m/s" reinit="true" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="der(v)" valueReference="4" causality="local" variability="continuous" description="der(v) = -g (0 at rest)">
      <Real unit="m/s2" derivative="4"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="g" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="e" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Coefficient of restitution">
      <Real min="0" max="1" start="0.7"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="h0" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Initial height">
      <Real unit="m" start="1"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="v_min" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="The ball comes to rest when it leaves the ground slower than this">
      <Real unit="m/s" start="0.01"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3"/>
      <Unknown index="5"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
