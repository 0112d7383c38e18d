<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ScaraTrajectory" guid="{aefd855e-8f50-4493-90c9-095875494486}" description="Reference trajectories of the two-link SCARA robot&apos;s tip (hold, straight line, circle; quintic time law): the joint angles and rates from closed-form inverse kinematics, and the tip position" version="0.1.0" generationTool="scara-fmu" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="ScaraTrajectory" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="ScaraTrajectory" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Lifecycle calls: instantiation, initialization, reset, FMU state"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Calls that return fmi2Error (always logged)"/>
    <Category name="logStatusFatal" description="Calls that return fmi2Fatal (never returned by these FMUs)"/>
    <Category name="logAll" description="Everything above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="theta1_ref" valueReference="10" description="Reference absolute angle of link 1 from the y axis" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta2_ref" valueReference="11" description="Reference absolute angle of link 2 from the y axis" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="omega1_ref" valueReference="12" description="Reference angular rate der(theta1_ref)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="omega2_ref" valueReference="13" description="Reference angular rate der(theta2_ref)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="x_ref" valueReference="14" description="Reference arm tip x = 2 l1 sin(theta1_ref) + 2 l2 sin(theta2_ref)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="y_ref" valueReference="15" description="Reference arm tip y = 2 l1 cos(theta1_ref) + 2 l2 cos(theta2_ref)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="path" valueReference="20" description="Path of the tip: 1 = hold the start pose, 2 = straight line to (x_end, y_end), 3 = circle around (x_center, y_center) through the start point" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="elbow" valueReference="21" description="Inverse-kinematics branch: 0 = the branch of the start pose, 1 = theta2 - theta1 in (0, pi), 2 = theta2 - theta1 in (-pi, 0); a branch without the start pose is refused" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="l1" valueReference="22" description="Joint-to-centre-of-gravity distance of link 1 (half its length, &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.07"/>
    </ScalarVariable>
    <ScalarVariable name="l2" valueReference="23" description="Joint-to-centre-of-gravity distance of link 2 (half its length, &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.056"/>
    </ScalarVariable>
    <ScalarVariable name="theta1_start" valueReference="30" description="theta1 at the start of the path (and before t_start)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-1000000" max="1000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta2_start" valueReference="31" description="theta2 at the start of the path (and before t_start)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-1000000" max="1000000" start="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="t_start" valueReference="32" description="Time the motion starts (line and circle)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="x_end" valueReference="40" description="Line: end point x" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.162"/>
    </ScalarVariable>
    <ScalarVariable name="y_end" valueReference="41" description="Line: end point y" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.14"/>
    </ScalarVariable>
    <ScalarVariable name="duration" valueReference="42" description="Line: duration of the motion (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="x_center" valueReference="50" description="Circle: center x (the radius is the distance from the center to the start point)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.092"/>
    </ScalarVariable>
    <ScalarVariable name="y_center" valueReference="51" description="Circle: center y" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.14"/>
    </ScalarVariable>
    <ScalarVariable name="period" valueReference="52" description="Circle: time per turn (&gt; 0); the motion takes turns * period" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="turns" valueReference="53" description="Circle: number of counter-clockwise turns (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="margin" valueReference="60" description="Distance the path keeps from the workspace boundary: |L1 - L2| + margin &lt;= r &lt;= L1 + L2 - margin" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.001"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1" dependencies="11" dependenciesKind="constant"/>
      <Unknown index="2" dependencies="12" dependenciesKind="constant"/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies="9 10 11 12" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="9 10 11 12" dependenciesKind="dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
