<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ScaraPlant" instantiationToken="{e77cf2e1-9111-4d39-9976-e21d7430a5aa}" description="Nonlinear two-link SCARA robot (Lagrange equations 16-21 of &apos;Position Control of 2-Link SCARA Robot by using Internal Model Control&apos;), torques in, joint angles, rates and arm-tip position out" version="0.1.0" generationTool="scara-fmu" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="ScaraPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="ScaraPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" recommendedIntermediateInputSmoothness="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg.m2/s">
      <BaseUnit kg="1" m="2" s="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="N.m" unit="N.m"/>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="rad [deg]" unit="rad" displayUnit="deg"/>
    <Float64Type name="rad/s [deg/s]" unit="rad/s" displayUnit="deg/s"/>
    <Float64Type name="m [mm]" unit="m" displayUnit="mm"/>
    <Float64Type name="rad/s" unit="rad/s"/>
    <Float64Type name="rad/s2" unit="rad/s2"/>
    <Float64Type name="kg" unit="kg"/>
    <Float64Type name="m" unit="m"/>
    <Float64Type name="kg.m2/s" unit="kg.m2/s"/>
    <Float64Type name="kg.m2" unit="kg.m2"/>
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
    <Float64 name="tau1" valueReference="1" description="Generalized torque on the absolute angle theta1 (motor 1)" causality="input" variability="continuous" declaredType="N.m" initial="exact" start="0"/>
    <Float64 name="tau2" valueReference="2" description="Generalized torque on the absolute angle theta2 (motor 2)" causality="input" variability="continuous" declaredType="N.m" initial="exact" start="0"/>
    <Float64 name="tau_time" valueReference="3" description="Time stamp of tau1, tau2: the communication point they belong to (connect ScaraController.tau_time). Torques stamped with the end of the step (t + h), which a master that steps the controller before the plant hands over, are held over the next step instead; unconnected, the torques just set are held" causality="input" variability="continuous" declaredType="s" initial="exact" start="0"/>
    <Float64 name="theta1" valueReference="10" description="Absolute angle of link 1 from the y axis" causality="output" variability="continuous" declaredType="rad [deg]" initial="calculated"/>
    <Float64 name="theta2" valueReference="11" description="Absolute angle of link 2 from the y axis" causality="output" variability="continuous" declaredType="rad [deg]" initial="calculated"/>
    <Float64 name="omega1" valueReference="12" description="Angular rate der(theta1)" causality="output" variability="continuous" declaredType="rad/s [deg/s]" initial="calculated"/>
    <Float64 name="omega2" valueReference="13" description="Angular rate der(theta2)" causality="output" variability="continuous" declaredType="rad/s [deg/s]" initial="calculated"/>
    <Float64 name="x" valueReference="14" description="Arm tip x = 2 l1 sin(theta1) + 2 l2 sin(theta2)" causality="output" variability="continuous" declaredType="m [mm]" initial="calculated"/>
    <Float64 name="y" valueReference="15" description="Arm tip y = 2 l1 cos(theta1) + 2 l2 cos(theta2)" causality="output" variability="continuous" declaredType="m [mm]" initial="calculated"/>
    <Float64 name="der(theta1)" valueReference="16" description="Model Exchange: time derivative of the state theta1 (= omega1)" causality="local" variability="continuous" declaredType="rad/s" initial="calculated" derivative="10"/>
    <Float64 name="der(theta2)" valueReference="17" description="Model Exchange: time derivative of the state theta2 (= omega2)" causality="local" variability="continuous" declaredType="rad/s" initial="calculated" derivative="11"/>
    <Float64 name="der(omega1)" valueReference="18" description="Model Exchange: angular acceleration of link 1, row 1 of J0(theta)^-1 (tau - D0(theta) omega^2 - F0 omega) (eq. 16)" causality="local" variability="continuous" declaredType="rad/s2" initial="calculated" derivative="12"/>
    <Float64 name="der(omega2)" valueReference="19" description="Model Exchange: angular acceleration of link 2, row 2 of J0(theta)^-1 (tau - D0(theta) omega^2 - F0 omega) (eq. 16)" causality="local" variability="continuous" declaredType="rad/s2" initial="calculated" derivative="13"/>
    <Float64 name="m1" valueReference="20" description="Mass of link 1" causality="parameter" variability="fixed" declaredType="kg" initial="exact" min="0" start="0.08"/>
    <Float64 name="m2" valueReference="21" description="Mass of link 2" causality="parameter" variability="fixed" declaredType="kg" initial="exact" min="0" start="0.064"/>
    <Float64 name="l1" valueReference="22" description="Joint-to-centre-of-gravity distance of link 1 (half its length)" causality="parameter" variability="fixed" declaredType="m" initial="exact" min="0" start="0.07"/>
    <Float64 name="l2" valueReference="23" description="Joint-to-centre-of-gravity distance of link 2 (half its length)" causality="parameter" variability="fixed" declaredType="m" initial="exact" min="0" start="0.056"/>
    <Float64 name="f1" valueReference="24" description="Viscous friction of motor shaft 1" causality="parameter" variability="fixed" declaredType="kg.m2/s" initial="exact" min="0" start="0.002"/>
    <Float64 name="f2" valueReference="25" description="Viscous friction of motor shaft 2 (acts on der(theta2) - der(theta1))" causality="parameter" variability="fixed" declaredType="kg.m2/s" initial="exact" min="0" start="0.002"/>
    <Float64 name="h1" valueReference="26" description="Moment of inertia of motor 1" causality="parameter" variability="fixed" declaredType="kg.m2" initial="exact" min="0" start="0.0025"/>
    <Float64 name="h2" valueReference="27" description="Moment of inertia of motor 2" causality="parameter" variability="fixed" declaredType="kg.m2" initial="exact" min="0" start="0.0025"/>
    <Float64 name="theta1_start" valueReference="30" description="Initial theta1" causality="parameter" variability="fixed" declaredType="rad [deg]" initial="exact" start="0"/>
    <Float64 name="theta2_start" valueReference="31" description="Initial theta2" causality="parameter" variability="fixed" declaredType="rad [deg]" initial="exact" start="0"/>
    <Float64 name="omega1_start" valueReference="32" description="Initial omega1" causality="parameter" variability="fixed" declaredType="rad/s [deg/s]" initial="exact" start="0"/>
    <Float64 name="omega2_start" valueReference="33" description="Initial omega2" causality="parameter" variability="fixed" declaredType="rad/s [deg/s]" initial="exact" start="0"/>
    <Float64 name="max_step" valueReference="40" description="Largest internal integrator step (Runge-Kutta, order 6): each communication step h is split into ceil(h/max_step) equal sub-steps" causality="parameter" variability="fixed" declaredType="s" initial="exact" min="1e-9" max="1" start="0.001"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="1000" dependenciesKind="dependent"/>
    <Output valueReference="11" dependencies="1000" dependenciesKind="dependent"/>
    <Output valueReference="12" dependencies="1000" dependenciesKind="dependent"/>
    <Output valueReference="13" dependencies="1000" dependenciesKind="dependent"/>
    <Output valueReference="14" dependencies="1000" dependenciesKind="dependent"/>
    <Output valueReference="15" dependencies="1000" dependenciesKind="dependent"/>
    <ContinuousStateDerivative valueReference="16" dependencies="12 1000" dependenciesKind="constant dependent"/>
    <ContinuousStateDerivative valueReference="17" dependencies="13 1000" dependenciesKind="constant dependent"/>
    <ContinuousStateDerivative valueReference="18" dependencies="1 2 10 11 12 13 1000" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="19" dependencies="1 2 10 11 12 13 1000" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="10" dependencies="30 1000" dependenciesKind="constant dependent"/>
    <InitialUnknown valueReference="11" dependencies="31 1000" dependenciesKind="constant dependent"/>
    <InitialUnknown valueReference="12" dependencies="32 1000" dependenciesKind="constant dependent"/>
    <InitialUnknown valueReference="13" dependencies="33 1000" dependenciesKind="constant dependent"/>
    <InitialUnknown valueReference="14" dependencies="22 23 30 31 1000" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="15" dependencies="22 23 30 31 1000" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="16" dependencies="32 1000" dependenciesKind="constant dependent"/>
    <InitialUnknown valueReference="17" dependencies="33 1000" dependenciesKind="constant dependent"/>
    <InitialUnknown valueReference="18" dependencies="1 2 20 21 22 23 24 25 26 27 30 31 32 33 1000" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="19" dependencies="1 2 20 21 22 23 24 25 26 27 30 31 32 33 1000" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
