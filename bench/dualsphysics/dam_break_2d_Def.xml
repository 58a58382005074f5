<?xml version="1.0" encoding="UTF-8" ?>
<!--
  The 2D dam break of bench/dualsphysics.sh, written for DualSPHysics' GenCase (v5.0.229, the
  binary that runs with the DualSPHysics 5.4 solver). The x-z plane; x = 0 is the inner face of
  the left wall, z = 0 the floor:
    tank 1.5 m long, walls 0.6 m, no obstacle; a 0.5 x 0.5 m water column at the left wall;
    boundary particles half a spacing outside the wall faces (x = -dp/2, x = 1.5 + dp/2,
    z = -dp/2, the walls up to z = 0.6 - dp/2), fluid particles from dp/2 to 0.5 - dp/2
    (the lattice is pointmin + k dp, pointmin at -10.5 dp, so particles sit at half spacings):
    272 boundary + 2 500 fluid particles at dp = 0.01 m, 542 + 10 000 at dp = 0.005 m.
  Model: DBC walls (DualSPHysics' default boundary), Verlet (an Euler step every 40 steps),
  Wendland kernel, h = 1.3 dp, artificial viscosity 0.1, density diffusion Fourtakas (DensityDT = 2)
  0.1, CFL 0.2, Tait EOS gamma 7, speedsystem fixed at 2.2147235 m/s with coefsound 10
  (c0 = 22.147 m/s = 10 sqrt(g 0.5 m), sphmovie's c0), hydrostatic start (rhopgradient = 2),
  TimeMax = TimeOut = 0.6 s (one output, at the end).
  dp is the variable Dp below (0.01 m here); bench/dualsphysics.sh writes a copy per dp with the
  value replaced, since this GenCase has no option to set a variable.
-->
<case>
  <casedef>
    <constantsdef>
      <gravity x="0" y="0" z="-9.81" units_comment="m/s^2" />
      <rhop0 value="1000" units_comment="kg/m^3" />
      <rhopgradient value="2" comment="hydrostatic start from each column's height" />
      <hswl value="0" auto="true" units_comment="m" />
      <gamma value="7" />
      <speedsystem value="2.2147235" auto="false" comment="sqrt(g 0.5 m)" units_comment="m/s" />
      <coefsound value="10" />
      <speedsound value="0" auto="true" comment="coefsound speedsystem = 22.147 m/s" />
      <hdp value="1.3" comment="h = 1.3 dp" />
      <cflnumber value="0.2" />
    </constantsdef>
    <mkconfig boundcount="240" fluidcount="9" />
    <geometry>
      <predefinition>
        <newvarcte Dp="0.01" _rem="particle spacing (m)" />
      </predefinition>
      <definition dp="#Dp" units_comment="m">
        <pointref x="0" y="0" z="0" />
        <pointmin x="#-10.5*Dp" y="0" z="#-10.5*Dp" />
        <pointmax x="1.7" y="0" z="1.0" />
      </definition>
      <commands>
        <mainlist>
          <setdrawmode mode="full" />
          <setmkfluid mk="0" />
          <drawbox comment="the water column: its outer particles at dp/2 inside the faces">
            <boxfill>solid</boxfill>
            <point x="#Dp/2" y="-1" z="#Dp/2" />
            <size x="#0.5-Dp" y="2" z="#0.5-Dp" />
          </drawbox>
          <setmkbound mk="0" />
          <drawbox comment="floor, left and right walls: dp/2 outside the faces, up to 0.6 - dp/2">
            <boxfill>bottom | left | right</boxfill>
            <point x="#-Dp/2" y="-1" z="#-Dp/2" />
            <size x="#1.5+Dp" y="2" z="0.6" />
          </drawbox>
        </mainlist>
      </commands>
    </geometry>
  </casedef>
  <execution>
    <parameters>
      <parameter key="StepAlgorithm" value="1" comment="Verlet" />
      <parameter key="VerletSteps" value="40" />
      <parameter key="Kernel" value="2" comment="Wendland" />
      <parameter key="ViscoTreatment" value="1" comment="artificial" />
      <parameter key="Visco" value="0.1" />
      <parameter key="ViscoBoundFactor" value="1" />
      <parameter key="DensityDT" value="2" comment="Fourtakas" />
      <parameter key="DensityDTvalue" value="0.1" />
      <parameter key="Shifting" value="0" />
      <parameter key="TimeMax" value="0.6" units_comment="s" />
      <parameter key="TimeOut" value="0.6" units_comment="s" />
      <simulationdomain comment="room above the walls for the run-up, so no particle leaves by the top">
        <posmin x="default" y="default" z="default" />
        <posmax x="default" y="default" z="default + 100%" />
      </simulationdomain>
    </parameters>
  </execution>
</case>
