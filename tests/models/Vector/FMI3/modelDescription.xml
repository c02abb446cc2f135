<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Vector"
  instantiationToken="{3c5e8a90-4d1f-4b7e-a2c6-8f9d0e1b2a34}"
  description="Test model: Float64 array input u[3] and output y = gain u; ds/dt = sum(u)"
  generationTool="fmrac-cosim plant_models" variableNamingConvention="structured">

  <ModelExchange modelIdentifier="Vector" needsCompletedIntegratorStep="false"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>

  <CoSimulation modelIdentifier="Vector" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Time and state events"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="1"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="u" valueReference="1" causality="input" variability="continuous" description="Input vector" start="1 2 3">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="y" valueReference="2" causality="output" variability="continuous" description="gain u">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="gain" valueReference="3" causality="parameter" variability="fixed" initial="exact" start="2"/>
    <Float64 name="s" valueReference="4" causality="output" variability="continuous" initial="exact" description="Integral of sum(u)" start="0"/>
    <Float64 name="der(s)" valueReference="5" causality="local" variability="continuous" derivative="4"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="2" dependencies="1"/>
    <Output valueReference="4"/>
    <ContinuousStateDerivative valueReference="5" dependencies="1"/>
    <InitialUnknown valueReference="2" dependencies="1"/>
    <InitialUnknown valueReference="5" dependencies="1"/>
  </ModelStructure>

</fmiModelDescription>
