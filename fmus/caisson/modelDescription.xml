<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="caisson"
  guid="{5f6c1c2e-6a4b-4f0e-9d1a-b7a1c0ffee02}"
  description="A caisson sliding on an elastic-plastic foundation: takes the horizontal force from the DEM and gives its displacement"
  generationTool="breakwater fmus/caisson (FMI 2.0 C interface in Rust)"
  version="0.1.0"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="caisson"
    canHandleVariableCommunicationStepSize="false"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="mass" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="Caisson mass M">
      <Real unit="kg" start="1e6"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="stiffness" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="Foundation stiffness k">
      <Real unit="N/m" start="1e9"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="yield_force" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="Sliding force F_y of the foundation">
      <Real unit="N" start="5e6"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="damping" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Viscous damping c">
      <Real unit="N.s/m" start="2e7"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="internal_step" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Longest internal step">
      <Real unit="s" start="1e-4"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="force" valueReference="5" causality="input" variability="continuous" description="Horizontal force on the caisson (positive landward)">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="displacement" valueReference="6" causality="output" variability="continuous" initial="exact" description="Horizontal displacement x (positive landward)">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="velocity" valueReference="7" causality="output" variability="continuous" initial="exact" description="Horizontal velocity">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="foundation_force" valueReference="8" causality="output" variability="continuous" initial="exact" description="Foundation resistance k (x - x_p)">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="slip" valueReference="9" causality="output" variability="continuous" initial="exact" description="Permanent slip x_p">
      <Real unit="m" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
