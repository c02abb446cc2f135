<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Logic"
  instantiationToken="{5b0c7c1e-2f7e-4c36-9a4f-6f3f1f0e2a11}"
  description="Test model: Integer and Boolean inputs and outputs; dx/dt = n while enable"
  generationTool="fmrac-cosim plant_models" variableNamingConvention="structured">

  <ModelExchange modelIdentifier="Logic" needsCompletedIntegratorStep="false"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>

  <CoSimulation modelIdentifier="Logic" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>

  <LogCategories>
    <Category name="logEvents" description="Time and state events"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="1"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" variability="continuous" initial="exact" description="State" start="0"/>
    <Float64 name="der(x)" valueReference="2" causality="local" variability="continuous" derivative="1"/>
    <Int32 name="n" valueReference="3" causality="input" variability="discrete" description="Rate while enabled" start="1"/>
    <Boolean name="enable" valueReference="4" causality="input" variability="discrete" description="Integrate while true" start="true"/>
    <Int32 name="twice" valueReference="5" causality="output" variability="discrete" description="2 n"/>
    <Boolean name="disabled" valueReference="6" causality="output" variability="discrete" description="not enable"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="5" dependencies="3"/>
    <Output valueReference="6" dependencies="4"/>
    <ContinuousStateDerivative valueReference="2" dependencies="3 4"/>
    <InitialUnknown valueReference="2" dependencies="3 4"/>
    <InitialUnknown valueReference="5" dependencies="3"/>
    <InitialUnknown valueReference="6" dependencies="4"/>
  </ModelStructure>

</fmiModelDescription>
