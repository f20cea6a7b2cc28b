<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="DualVController"
  guid="{bb0ddf78-cff3-eb53-513b-70cc84e5e1b0}"
  description="Dual-V trajectory generator and controller: closed-shape programs re-timed to C2, joint-space PD with computed feedforward and internal-force projection"
  generationTool="dualv-fmi2 0.1.0"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="DualVController"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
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
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000.0"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Timing" description="Time law lambda(t) of the closed shapes">
      <Enumeration>
        <Item name="classical" value="1" description="lambda affine in t (eq. 9-11): jumps in velocity and acceleration at the shape ends"/>
        <Item name="trapezoid" value="2" description="Trapezoidal velocity profile of lambda (eq. 16): C2"/>
        <Item name="trapezoid_c3" value="3" description="Jerk-continuous trapezoid: C3"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Feedforward" description="Model of the feedforward torque">
      <Enumeration>
        <Item name="none" value="1" description="PD only"/>
        <Item name="paper" value="2" description="The paper&apos;s model tau_1 + tau_2 + tau_3 (eq. 3)"/>
        <Item name="paper_no_tau3" value="3" description="The paper&apos;s model without tau_3 (two-mass couplers)"/>
        <Item name="exact" value="4" description="The exact rigid-body model, minimum-norm distribution"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Model events: program loaded (name, segments, duration), the built-in reference experiment used when no resources folder is given"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
    <Category name="logStatusWarning" description="Messages of calls that returned fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that returned fmi2Discard"/>
    <Category name="logStatusError" description="Messages of calls that returned fmi2Error"/>
    <Category name="logStatusFatal" description="Messages of calls that returned fmi2Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="14.5" stepSize="0.0001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="q[1]" valueReference="1" description="Measured angle of crank 1 (start: the home pose&apos;s, so that an input no master has set is the robot at home)" causality="input" variability="continuous">
      <Real unit="rad" start="0.6485331266956497"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="q[2]" valueReference="2" description="Measured angle of crank 2" causality="input" variability="continuous">
      <Real unit="rad" start="2.493059526894143"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="q[3]" valueReference="3" description="Measured angle of crank 3" causality="input" variability="continuous">
      <Real unit="rad" start="-2.493059526894143"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="q[4]" valueReference="4" description="Measured angle of crank 4" causality="input" variability="continuous">
      <Real unit="rad" start="-0.6485331266956497"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="tau[1]" valueReference="11" description="Torque command of motor 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="tau[2]" valueReference="12" description="Torque command of motor 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="tau[3]" valueReference="13" description="Torque command of motor 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="tau[4]" valueReference="14" description="Torque command of motor 4" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="q_d[1]" valueReference="21" description="Desired angle of crank 1, IK(X_d)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="q_d[2]" valueReference="22" description="Desired angle of crank 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="q_d[3]" valueReference="23" description="Desired angle of crank 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="q_d[4]" valueReference="24" description="Desired angle of crank 4" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="X_d[1]" valueReference="31" description="Desired plate x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="X_d[2]" valueReference="32" description="Desired plate y" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="X_d[3]" valueReference="33" description="Desired plate angle theta" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="Xdot_d[1]" valueReference="41" description="Desired plate velocity along x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="Xdot_d[2]" valueReference="42" description="Desired plate velocity along y" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="Xdot_d[3]" valueReference="43" description="Desired plate angular velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="Xddot_d[1]" valueReference="51" description="Desired plate acceleration along x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="Xddot_d[2]" valueReference="52" description="Desired plate acceleration along y" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="Xddot_d[3]" valueReference="53" description="Desired plate angular acceleration" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="X_est[1]" valueReference="61" description="Plate x from forward kinematics of the measured angles" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="X_est[2]" valueReference="62" description="Plate y from forward kinematics of the measured angles" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="X_est[3]" valueReference="63" description="Plate angle from forward kinematics of the measured angles" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="tau_internal" valueReference="70" description="Norm of the null-space (internal-force) component of the torque before projection" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="lambda" valueReference="71" description="Path parameter: lambda in [0, 2 pi] rad on a shape, the move&apos;s progress in [0, 1] on a move, 0 at rest" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="segment" valueReference="72" description="Program segment of the last tick, 1-based" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="fault" valueReference="73" description="True once the controller has faulted (tracking error, non-finite measurement, ...): it then sends zero torque; the reason is logged" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="kp" valueReference="101" description="Proportional gain, the same for every joint (eq. 17)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" min="0.0" start="1787.504964308082"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="kd" valueReference="102" description="Derivative gain, the same for every joint (eq. 17)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0.0" start="28.449025087093318"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="velocity_cutoff" valueReference="103" description="Cutoff of the low-pass filter that estimates velocities from the measured angles: &gt; 0 and below the Nyquist frequency 0.5 / period" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="0.0" start="400.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="timing" valueReference="104" description="Time law of the closed shapes (timing_code, when not 0, overrides it)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Timing" min="1" max="3" start="2"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="blend_time" valueReference="105" description="Acceleration and deceleration time tau of the trapezoid laws (eq. 16)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.1"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="feedforward" valueReference="106" description="Model of the feedforward torque (eq. 18)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Feedforward" min="1" max="4" start="2"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="projection" valueReference="107" description="Project the torque onto the range of Jm^T to remove internal forces (eq. 19-20)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="torque_limit" valueReference="108" description="Peak torque per motor (&gt; 0); a larger command is scaled down uniformly" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0.0" start="127.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="program" valueReference="109" description="Trajectory program as text: TOML, or JSON when it starts with &apos;{&apos; (the format is in documentation/index.html). Empty, with program_file empty too: the reference experiment (resources/reference.toml). Set program or program_file, not both" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="period" valueReference="110" description="Control period: one tick at t0 + k period (k = 0, 1, ...); a communication point within 1e-3 period of a tick is at that tick; doStep runs the ticks that fall in its interval. At least 1e-6 s, and a doStep may hold at most 1e7 ticks" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" start="0.0001"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="max_joint_error" valueReference="111" description="Joint tracking error that faults the controller (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0.0" start="0.1"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="parameter_file" valueReference="112" description="Mechanism parameter file of the controller&apos;s model (TOML or JSON, as read by dualv-model, the same form as DualVPlant&apos;s parameter_file; see documentation/index.html); empty for the built-in Dual-V. A relative path is taken from the resources folder. The start values of kp, kd and q are the Dual-V&apos;s" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="program_file" valueReference="113" description="Trajectory program as a file (TOML, or JSON when the name ends in .json). A relative path is taken from the working directory of the process that loads the FMU; if no such file exists there, from the FMU&apos;s resources folder (where the shipped programs are, e.g. reference.toml). Set program or program_file, not both" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="timing_code" valueReference="114" description="The time law as an Integer, for the tools that cannot set an Enumeration (libcosim ignores FMI 2.0 Enumeration variables): 0 (default) uses timing; 1 classical, 2 trapezoid, 3 trapezoid_c3 override it" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="3" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies="1 2 3 4"/>
      <Unknown index="6" dependencies="1 2 3 4"/>
      <Unknown index="7" dependencies="1 2 3 4"/>
      <Unknown index="8" dependencies="1 2 3 4"/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies="1 2 3 4"/>
      <Unknown index="23" dependencies="1 2 3 4"/>
      <Unknown index="24" dependencies="1 2 3 4"/>
      <Unknown index="25" dependencies="1 2 3 4"/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies="1 2 3 4"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5" dependencies="1 2 3 4 29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="6" dependencies="1 2 3 4 29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="7" dependencies="1 2 3 4 29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="8" dependencies="1 2 3 4 29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="9" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="10" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="11" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="12" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="13" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="14" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="15" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="16" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="17" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="18" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="19" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="20" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="21" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="22" dependencies="1 2 3 4 29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="23" dependencies="1 2 3 4 29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="24" dependencies="1 2 3 4 29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="25" dependencies="1 2 3 4 29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="26" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="27" dependencies="29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
      <Unknown index="28" dependencies="1 2 3 4 29 30 31 32 33 34 35 36 37 38 39 40 41 42"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
