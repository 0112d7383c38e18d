<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ScaraController" instantiationToken="{8587f33b-f4e1-4fb3-a888-7e1d0f65439e}" description="IMC position controller of the two-link SCARA robot with IMC filter and reference filter (section 3 of &apos;Position Control of 2-Link SCARA Robot by using Internal Model Control&apos;); PID of Table 3 selectable" version="0.1.0" generationTool="scara-fmu" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="ScaraController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="ScaraController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" recommendedIntermediateInputSmoothness="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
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
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m/(rad.s)">
      <BaseUnit kg="1" m="2" s="-3" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="rad [deg]" unit="rad" displayUnit="deg"/>
    <Float64Type name="N.m" unit="N.m"/>
    <Float64Type name="s" unit="s"/>
    <Float64Type name="N.m/rad" unit="N.m/rad"/>
    <Float64Type name="N.m/(rad.s)" unit="N.m/(rad.s)"/>
    <Float64Type name="N.m.s/rad" unit="N.m.s/rad"/>
    <Float64Type name="1/s" unit="1/s"/>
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
    <Float64 name="theta1" valueReference="1" description="Measured absolute angle of link 1 (from the plant)" causality="input" variability="continuous" declaredType="rad [deg]" initial="exact" min="-1000000" max="1000000" start="0"/>
    <Float64 name="theta2" valueReference="2" description="Measured absolute angle of link 2 (from the plant)" causality="input" variability="continuous" declaredType="rad [deg]" initial="exact" min="-1000000" max="1000000" start="0"/>
    <Float64 name="theta1_ref" valueReference="3" description="Reference for theta1 (used when reference = external)" causality="input" variability="continuous" declaredType="rad [deg]" initial="exact" min="-1000000" max="1000000" start="0"/>
    <Float64 name="theta2_ref" valueReference="4" description="Reference for theta2 (used when reference = external)" causality="input" variability="continuous" declaredType="rad [deg]" initial="exact" min="-1000000" max="1000000" start="0"/>
    <Float64 name="tau1" valueReference="10" description="Torque command for joint 1 (to the plant&apos;s tau1)" causality="output" variability="continuous" declaredType="N.m" initial="calculated"/>
    <Float64 name="tau2" valueReference="11" description="Torque command for joint 2 (to the plant&apos;s tau2)" causality="output" variability="continuous" declaredType="N.m" initial="calculated"/>
    <Float64 name="tau_time" valueReference="12" description="Time stamp of tau1, tau2: the communication point they belong to, the start of the step over which they are to be held (to the plant&apos;s tau_time: lets it hold them over the right step in a master that steps the controller first)" causality="output" variability="continuous" declaredType="s" initial="calculated"/>
    <Float64 name="theta1_ref_filtered" valueReference="20" description="Reference after the reference filter 1/(Tr1 s + 1), at the communication point (IMC); the raw reference (PID)" causality="local" variability="continuous" declaredType="rad [deg]" initial="calculated"/>
    <Float64 name="theta2_ref_filtered" valueReference="21" description="Reference after the reference filter 1/(Tr2 s + 1), at the communication point (IMC); the raw reference (PID)" causality="local" variability="continuous" declaredType="rad [deg]" initial="calculated"/>
    <Float64 name="model_theta1" valueReference="22" description="Output theta1 of the internal model P~ (literal IMC structure; 0 otherwise)" causality="local" variability="continuous" declaredType="rad [deg]" initial="calculated"/>
    <Float64 name="model_theta2" valueReference="23" description="Output theta2 of the internal model P~ (literal IMC structure; 0 otherwise)" causality="local" variability="continuous" declaredType="rad [deg]" initial="calculated"/>
    <Int32 name="mode" valueReference="30" description="Control law: 1 = IMC (Internal Model Control, paper section 3), 2 = PID (paper Table 3)" causality="parameter" variability="fixed" initial="exact" min="1" max="2" start="1"/>
    <Int32 name="structure" valueReference="31" description="IMC realisation: 1 = classical equivalent C = Q (I - P~ Q)^-1 (internally stable), 2 = literal IMC with the internal model P~ in parallel (marginally stable)" causality="parameter" variability="fixed" initial="exact" min="1" max="2" start="1"/>
    <Int32 name="reference" valueReference="32" description="Reference source: 1 = internal step at step_time to (step_theta1, step_theta2), 2 = external inputs theta1_ref, theta2_ref" causality="parameter" variability="fixed" initial="exact" min="1" max="2" start="1"/>
    <Int32 name="master_delay" valueReference="33" description="The older form of master_algorithm, for parameter sets that pin it: -1 (default) = as master_algorithm; 0 = Gauss-Seidel (the torques use the angles set at the same point); 1 = Jacobi (every torque uses the angles predicted one step ahead with the internal model)" causality="parameter" variability="fixed" initial="exact" min="-1" max="1" start="-1"/>
    <Int32 name="master_algorithm" valueReference="34" description="The co-simulation master&apos;s algorithm: 0 (default) = automatic, detected from the order of the master&apos;s calls and the angles&apos; response; 1 = Gauss-Seidel (angles set before the torques are read); 2 = Jacobi (torques read before the angles are set, predicted one step ahead); 3 = staggered, plant stepped first; 4 = staggered, controller stepped first (outputs read after each FMU&apos;s step)" causality="parameter" variability="fixed" initial="exact" min="0" max="4" start="0"/>
    <Float64 name="lambda1" valueReference="40" description="IMC filter time constant of joint 1 (&gt; 0)" causality="parameter" variability="fixed" declaredType="s" initial="exact" min="0" start="0.01"/>
    <Float64 name="lambda2" valueReference="41" description="IMC filter time constant of joint 2 (&gt; 0)" causality="parameter" variability="fixed" declaredType="s" initial="exact" min="0" start="0.01"/>
    <Int32 name="n1" valueReference="42" description="IMC filter order of joint 1: f1 = (n1 lambda1 s + 1)/(lambda1 s + 1)^n1" causality="parameter" variability="fixed" initial="exact" min="3" max="6" start="3"/>
    <Int32 name="n2" valueReference="43" description="IMC filter order of joint 2: f2 = (n2 lambda2 s + 1)/(lambda2 s + 1)^n2" causality="parameter" variability="fixed" initial="exact" min="3" max="6" start="3"/>
    <Float64 name="Tr1" valueReference="44" description="Reference filter time constant of joint 1; negative (default) = automatic n1*lambda1, 0 = no reference filter" causality="parameter" variability="fixed" declaredType="s" initial="exact" start="-1"/>
    <Float64 name="Tr2" valueReference="45" description="Reference filter time constant of joint 2; negative (default) = automatic n2*lambda2, 0 = no reference filter" causality="parameter" variability="fixed" declaredType="s" initial="exact" start="-1"/>
    <Float64 name="Tr1_effective" valueReference="46" description="Reference filter time constant used for joint 1" causality="calculatedParameter" variability="fixed" declaredType="s" initial="calculated"/>
    <Float64 name="Tr2_effective" valueReference="47" description="Reference filter time constant used for joint 2" causality="calculatedParameter" variability="fixed" declaredType="s" initial="calculated"/>
    <Float64 name="Kp1" valueReference="50" description="PID proportional gain, joint 1" causality="parameter" variability="fixed" declaredType="N.m/rad" initial="exact" min="0" start="0.5"/>
    <Float64 name="Ki1" valueReference="51" description="PID integral gain, joint 1" causality="parameter" variability="fixed" declaredType="N.m/(rad.s)" initial="exact" min="0" start="0.5"/>
    <Float64 name="Kd1" valueReference="52" description="PID derivative gain, joint 1" causality="parameter" variability="fixed" declaredType="N.m.s/rad" initial="exact" min="0" start="0.5"/>
    <Float64 name="Kp2" valueReference="53" description="PID proportional gain, joint 2" causality="parameter" variability="fixed" declaredType="N.m/rad" initial="exact" min="0" start="1"/>
    <Float64 name="Ki2" valueReference="54" description="PID integral gain, joint 2" causality="parameter" variability="fixed" declaredType="N.m/(rad.s)" initial="exact" min="0" start="1"/>
    <Float64 name="Kd2" valueReference="55" description="PID derivative gain, joint 2" causality="parameter" variability="fixed" declaredType="N.m.s/rad" initial="exact" min="0" start="1"/>
    <Float64 name="N" valueReference="56" description="PID derivative filter bandwidth: D term Kd N s/(s + N) (&gt; 0)" causality="parameter" variability="fixed" declaredType="1/s" initial="exact" min="0" start="100"/>
    <Float64 name="m1" valueReference="60" description="Nominal model: mass of link 1" causality="parameter" variability="fixed" declaredType="kg" initial="exact" min="0" start="0.08"/>
    <Float64 name="m2" valueReference="61" description="Nominal model: mass of link 2" causality="parameter" variability="fixed" declaredType="kg" initial="exact" min="0" start="0.064"/>
    <Float64 name="l1" valueReference="62" description="Nominal model: joint-to-centre-of-gravity distance of link 1" causality="parameter" variability="fixed" declaredType="m" initial="exact" min="0" start="0.07"/>
    <Float64 name="l2" valueReference="63" description="Nominal model: joint-to-centre-of-gravity distance of link 2" causality="parameter" variability="fixed" declaredType="m" initial="exact" min="0" start="0.056"/>
    <Float64 name="f1" valueReference="64" description="Nominal model: viscous friction of motor shaft 1" causality="parameter" variability="fixed" declaredType="kg.m2/s" initial="exact" min="0" start="0.002"/>
    <Float64 name="f2" valueReference="65" description="Nominal model: viscous friction of motor shaft 2" causality="parameter" variability="fixed" declaredType="kg.m2/s" initial="exact" min="0" start="0.002"/>
    <Float64 name="h1" valueReference="66" description="Nominal model: moment of inertia of motor 1" causality="parameter" variability="fixed" declaredType="kg.m2" initial="exact" min="0" start="0.0025"/>
    <Float64 name="h2" valueReference="67" description="Nominal model: moment of inertia of motor 2" causality="parameter" variability="fixed" declaredType="kg.m2" initial="exact" min="0" start="0.0025"/>
    <Float64 name="step_time" valueReference="70" description="Time of the internal reference step" causality="parameter" variability="fixed" declaredType="s" initial="exact" start="0.1"/>
    <Float64 name="step_theta1" valueReference="71" description="Internal step reference for theta1 after step_time (0 before)" causality="parameter" variability="fixed" declaredType="rad [deg]" initial="exact" start="0.5235987755982988"/>
    <Float64 name="step_theta2" valueReference="72" description="Internal step reference for theta2 after step_time (0 before)" causality="parameter" variability="fixed" declaredType="rad [deg]" initial="exact" start="0"/>
    <Float64 name="sample_period" valueReference="73" description="Model Exchange: the sampling period h; the controller samples its inputs at the time events t0 + k h (and step_time) and holds its outputs between them. Unused in Co-Simulation, where the communication step is the sampling period" causality="parameter" variability="fixed" declaredType="s" initial="exact" min="0" start="0.001"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="1 2 3 4 1000" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <Output valueReference="11" dependencies="1 2 3 4 1000" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <Output valueReference="12" dependencies="1000" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="10" dependencies="1 2 3 4 30 32 40 41 42 43 44 45 50 52 56 60 61 62 63 66 70 71 72 1000" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="11" dependencies="1 2 3 4 30 32 40 41 42 43 44 45 53 55 56 61 62 63 67 70 71 72 1000" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="12" dependencies="1000" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="46" dependencies="40 42 44 1000" dependenciesKind="dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="47" dependencies="41 43 45 1000" dependenciesKind="dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
