<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ScaraPlant" guid="{e77cf2e1-9111-4d39-9976-e21d7430a5aa}" description="Nonlinear two-link SCARA robot (Lagrange equations 16-21 of &apos;Position Control of 2-Link SCARA Robot by using Internal Model Control&apos;), torques in, joint angles, rates and arm-tip position out" version="0.1.0" generationTool="scara-fmu" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="ScaraPlant" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="ScaraPlant" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <ScalarVariable name="tau1" valueReference="1" description="Generalized torque on the absolute angle theta1 (motor 1)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau2" valueReference="2" description="Generalized torque on the absolute angle theta2 (motor 2)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_time" valueReference="3" description="Time stamp of tau1, tau2: the communication point they belong to (connect ScaraController.tau_time). Torques stamped with the end of the step (t + h), which a master that steps the controller before the plant hands over, are held over the next step instead; unconnected, the torques just set are held" causality="input" variability="continuous">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta1" valueReference="10" description="Absolute angle of link 1 from the y axis" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta2" valueReference="11" description="Absolute angle of link 2 from the y axis" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="omega1" valueReference="12" description="Angular rate der(theta1)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="omega2" valueReference="13" description="Angular rate der(theta2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="14" description="Arm tip x = 2 l1 sin(theta1) + 2 l2 sin(theta2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="15" description="Arm tip y = 2 l1 cos(theta1) + 2 l2 cos(theta2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="der(theta1)" valueReference="16" description="Model Exchange: time derivative of the state theta1 (= omega1)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="4"/>
    </ScalarVariable>
    <ScalarVariable name="der(theta2)" valueReference="17" description="Model Exchange: time derivative of the state theta2 (= omega2)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="5"/>
    </ScalarVariable>
    <ScalarVariable name="der(omega1)" valueReference="18" description="Model Exchange: angular acceleration of link 1, row 1 of J0(theta)^-1 (tau - D0(theta) omega^2 - F0 omega) (eq. 16)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="6"/>
    </ScalarVariable>
    <ScalarVariable name="der(omega2)" valueReference="19" description="Model Exchange: angular acceleration of link 2, row 2 of J0(theta)^-1 (tau - D0(theta) omega^2 - F0 omega) (eq. 16)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="7"/>
    </ScalarVariable>
    <ScalarVariable name="m1" valueReference="20" description="Mass of link 1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" start="0.08"/>
    </ScalarVariable>
    <ScalarVariable name="m2" valueReference="21" description="Mass of link 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" start="0.064"/>
    </ScalarVariable>
    <ScalarVariable name="l1" valueReference="22" description="Joint-to-centre-of-gravity distance of link 1 (half its length)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.07"/>
    </ScalarVariable>
    <ScalarVariable name="l2" valueReference="23" description="Joint-to-centre-of-gravity distance of link 2 (half its length)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.056"/>
    </ScalarVariable>
    <ScalarVariable name="f1" valueReference="24" description="Viscous friction of motor shaft 1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2/s" min="0" start="0.002"/>
    </ScalarVariable>
    <ScalarVariable name="f2" valueReference="25" description="Viscous friction of motor shaft 2 (acts on der(theta2) - der(theta1))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2/s" min="0" start="0.002"/>
    </ScalarVariable>
    <ScalarVariable name="h1" valueReference="26" description="Moment of inertia of motor 1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0" start="0.0025"/>
    </ScalarVariable>
    <ScalarVariable name="h2" valueReference="27" description="Moment of inertia of motor 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0" start="0.0025"/>
    </ScalarVariable>
    <ScalarVariable name="theta1_start" valueReference="30" description="Initial theta1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta2_start" valueReference="31" description="Initial theta2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="omega1_start" valueReference="32" description="Initial omega1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="omega2_start" valueReference="33" description="Initial omega2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="max_step" valueReference="40" description="Largest internal integrator step (Runge-Kutta, order 6): each communication step h is split into ceil(h/max_step) equal sub-steps" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-9" max="1" start="0.001"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="10" dependencies="6" dependenciesKind="constant"/>
      <Unknown index="11" dependencies="7" dependenciesKind="constant"/>
      <Unknown index="12" dependencies="1 2 4 5 6 7" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="1 2 4 5 6 7" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4" dependencies="22" dependenciesKind="constant"/>
      <Unknown index="5" dependencies="23" dependenciesKind="constant"/>
      <Unknown index="6" dependencies="24" dependenciesKind="constant"/>
      <Unknown index="7" dependencies="25" dependenciesKind="constant"/>
      <Unknown index="8" dependencies="16 17 22 23" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="16 17 22 23" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="24" dependenciesKind="constant"/>
      <Unknown index="11" dependencies="25" dependenciesKind="constant"/>
      <Unknown index="12" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
