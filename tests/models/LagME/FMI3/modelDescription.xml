<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="LagME"
  instantiationToken="{0e7b4c21-6a3d-4f58-9c1e-2b8d7f6a5e43}"
  description="Test model: first-order lag dy/dt = (u - y) / T; Model Exchange only"
  generationTool="fmrac-cosim plant_models" variableNamingConvention="structured">

  <ModelExchange modelIdentifier="LagME" needsCompletedIntegratorStep="false"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>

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
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="u" valueReference="1" causality="input" variability="continuous" description="Input" unit="V" start="1"/>
    <Float64 name="y" valueReference="2" causality="output" variability="continuous" initial="exact" description="Output (state)" unit="V" start="0"/>
    <Float64 name="der(y)" valueReference="3" causality="local" variability="continuous" derivative="2"/>
    <Float64 name="T" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Time constant" unit="s" start="0.5"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="2"/>
    <ContinuousStateDerivative valueReference="3"/>
    <InitialUnknown valueReference="3"/>
  </ModelStructure>

</fmiModelDescription>
