<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BouncingBall"
  instantiationToken="{c0221bfc-b28a-49fd-9b03-d3f506fc5301}"
  description="Test model: a ball dropped from h0 bouncing with restitution e (state events)"
  generationTool="fmrac-cosim plant_models" variableNamingConvention="structured">

  <ModelExchange modelIdentifier="BouncingBall" needsCompletedIntegratorStep="false"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>

  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>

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
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time" unit="s"/>
    <Float64 name="h" valueReference="1" causality="output" variability="continuous" initial="calculated" description="Height (state), h(0) = h0" unit="m" reinit="true"/>
    <Float64 name="der(h)" valueReference="2" causality="local" variability="continuous" description="der(h) = v" unit="m/s" derivative="1"/>
    <Float64 name="v" valueReference="3" causality="output" variability="continuous" initial="exact" description="Velocity (state)" unit="m/s" reinit="true" start="0"/>
    <Float64 name="der(v)" valueReference="4" causality="local" variability="continuous" description="der(v) = -g (0 at rest)" unit="m/s2" derivative="3"/>
    <Float64 name="g" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration" unit="m/s2" start="9.81"/>
    <Float64 name="e" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Coefficient of restitution" min="0" max="1" start="0.7"/>
    <Float64 name="h0" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Initial height" unit="m" start="1"/>
    <Float64 name="v_min" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="The ball comes to rest when it leaves the ground slower than this" unit="m/s" start="0.01"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="3"/>
    <ContinuousStateDerivative valueReference="2"/>
    <ContinuousStateDerivative valueReference="4"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="4"/>
    <EventIndicator valueReference="1"/>
  </ModelStructure>

</fmiModelDescription>
