<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="TimeEvents"
  instantiationToken="{1fd86c25-c546-41ba-855a-2c93c4b20b6b}"
  description="Test model: dx/dt = k, k incremented by 1 at every time event t_n = n period"
  generationTool="fmrac-cosim plant_models" variableNamingConvention="structured">

  <ModelExchange modelIdentifier="TimeEvents" needsCompletedIntegratorStep="false"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>

  <CoSimulation modelIdentifier="TimeEvents" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Time and state events"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="1" tolerance="1e-8"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time" unit="s"/>
    <Float64 name="x" valueReference="1" causality="output" variability="continuous" initial="exact" description="State, piecewise linear" start="0"/>
    <Float64 name="der(x)" valueReference="2" causality="local" variability="continuous" description="der(x) = k" derivative="1"/>
    <Int32 name="k" valueReference="3" causality="output" variability="discrete" initial="calculated" description="Number of time events so far"/>
    <Float64 name="period" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Time between events (t_n = n period, n >= 1)" unit="s" start="0.3"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="3"/>
    <ContinuousStateDerivative valueReference="2"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
  </ModelStructure>

</fmiModelDescription>
