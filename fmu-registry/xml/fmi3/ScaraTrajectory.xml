<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ScaraTrajectory" instantiationToken="{aefd855e-8f50-4493-90c9-095875494486}" description="Reference trajectories of the two-link SCARA robot&apos;s tip (hold, straight line, circle; quintic time law): the joint angles and rates from closed-form inverse kinematics, and the tip position" version="0.1.0" generationTool="scara-fmu" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="ScaraTrajectory" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="ScaraTrajectory" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" recommendedIntermediateInputSmoothness="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
  <TypeDefinitions>
    <Float64Type name="rad [deg]" unit="rad" displayUnit="deg"/>
    <Float64Type name="rad/s [deg/s]" unit="rad/s" displayUnit="deg/s"/>
    <Float64Type name="m [mm]" unit="m" displayUnit="mm"/>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="s" unit="s"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Lifecycle calls: instantiation, initialization, reset, FMU state"/>
    <Category name="logStatusWarning" description="Calls that return fmi3Warning"/>
    <Category name="logStatusDiscard" description="Calls that return fmi3Discard"/>
    <Category name="logStatusError" description="Calls that return fmi3Error (always logged)"/>
    <Category name="logStatusFatal" description="Calls that return fmi3Fatal (never returned by these FMUs)"/>
    <Category name="logAll" description="Everything above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000" description="Simulation time: the independent variable (s); set by fmi3EnterInitializationMode&apos;s startTime, fmi3DoStep and fmi3SetTime" causality="independent" variability="continuous"/>
    <Float64 name="theta1_ref" valueReference="10" description="Reference absolute angle of link 1 from the y axis" causality="output" variability="continuous" declaredType="rad [deg]" initial="calculated"/>
    <Float64 name="theta2_ref" valueReference="11" description="Reference absolute angle of link 2 from the y axis" causality="output" variability="continuous" declaredType="rad [deg]" initial="calculated"/>
    <Float64 name="omega1_ref" valueReference="12" description="Reference angular rate der(theta1_ref)" causality="output" variability="continuous" declaredType="rad/s [deg/s]" initial="calculated"/>
    <Float64 name="omega2_ref" valueReference="13" description="Reference angular rate der(theta2_ref)" causality="output" variability="continuous" declaredType="rad/s [deg/s]" initial="calculated"/>
    <Float64 name="x_ref" valueReference="14" description="Reference arm tip x = 2 l1 sin(theta1_ref) + 2 l2 sin(theta2_ref)" causality="output" variability="continuous" declaredType="m [mm]" initial="calculated"/>
    <Float64 name="y_ref" valueReference="15" description="Reference arm tip y = 2 l1 cos(theta1_ref) + 2 l2 cos(theta2_ref)" causality="output" variability="continuous" declaredType="m [mm]" initial="calculated"/>
    <Int32 name="path" valueReference="20" description="Path of the tip: 1 = hold the start pose, 2 = straight line to (x_end, y_end), 3 = circle around (x_center, y_center) through the start point" causality="parameter" variability="fixed" initial="exact" min="1" max="3" start="1"/>
    <Int32 name="elbow" valueReference="21" description="Inverse-kinematics branch: 0 = the branch of the start pose, 1 = theta2 - theta1 in (0, pi), 2 = theta2 - theta1 in (-pi, 0); a branch without the start pose is refused" causality="parameter" variability="fixed" initial="exact" min="0" max="2" start="0"/>
    <Float64 name="l1" valueReference="22" description="Joint-to-centre-of-gravity distance of link 1 (half its length, &gt; 0)" causality="parameter" variability="fixed" declaredType="m" initial="exact" min="0" start="0.07"/>
    <Float64 name="l2" valueReference="23" description="Joint-to-centre-of-gravity distance of link 2 (half its length, &gt; 0)" causality="parameter" variability="fixed" declaredType="m" initial="exact" min="0" start="0.056"/>
    <Float64 name="theta1_start" valueReference="30" description="theta1 at the start of the path (and before t_start)" causality="parameter" variability="fixed" declaredType="rad [deg]" initial="exact" min="-1000000" max="1000000" start="0"/>
    <Float64 name="theta2_start" valueReference="31" description="theta2 at the start of the path (and before t_start)" causality="parameter" variability="fixed" declaredType="rad [deg]" initial="exact" min="-1000000" max="1000000" start="1.5707963267948966"/>
    <Float64 name="t_start" valueReference="32" description="Time the motion starts (line and circle)" causality="parameter" variability="fixed" declaredType="s" initial="exact" start="0.1"/>
    <Float64 name="x_end" valueReference="40" description="Line: end point x" causality="parameter" variability="fixed" declaredType="m" initial="exact" start="0.162"/>
    <Float64 name="y_end" valueReference="41" description="Line: end point y" causality="parameter" variability="fixed" declaredType="m" initial="exact" start="0.14"/>
    <Float64 name="duration" valueReference="42" description="Line: duration of the motion (&gt; 0)" causality="parameter" variability="fixed" declaredType="s" initial="exact" min="0" start="0.5"/>
    <Float64 name="x_center" valueReference="50" description="Circle: center x (the radius is the distance from the center to the start point)" causality="parameter" variability="fixed" declaredType="m" initial="exact" start="0.092"/>
    <Float64 name="y_center" valueReference="51" description="Circle: center y" causality="parameter" variability="fixed" declaredType="m" initial="exact" start="0.14"/>
    <Float64 name="period" valueReference="52" description="Circle: time per turn (&gt; 0); the motion takes turns * period" causality="parameter" variability="fixed" declaredType="s" initial="exact" min="0" start="1"/>
    <Float64 name="turns" valueReference="53" description="Circle: number of counter-clockwise turns (&gt; 0)" causality="parameter" variability="fixed" initial="exact" min="0" start="1"/>
    <Float64 name="margin" valueReference="60" description="Distance the path keeps from the workspace boundary: |L1 - L2| + margin &lt;= r &lt;= L1 + L2 - margin" causality="parameter" variability="fixed" declaredType="m" initial="exact" min="0" start="0.001"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="1000" dependenciesKind="dependent"/>
    <Output valueReference="11" dependencies="1000" dependenciesKind="dependent"/>
    <Output valueReference="12" dependencies="1000" dependenciesKind="dependent"/>
    <Output valueReference="13" dependencies="1000" dependenciesKind="dependent"/>
    <Output valueReference="14" dependencies="1000" dependenciesKind="dependent"/>
    <Output valueReference="15" dependencies="1000" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="10" dependencies="30 1000" dependenciesKind="constant dependent"/>
    <InitialUnknown valueReference="11" dependencies="31 1000" dependenciesKind="constant dependent"/>
    <InitialUnknown valueReference="12" dependencies="1000" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="13" dependencies="1000" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="14" dependencies="22 23 30 31 1000" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="15" dependencies="22 23 30 31 1000" dependenciesKind="dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
