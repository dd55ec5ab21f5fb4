<?xml version="1.0"?>
<!-- Expanded from IFL-CAMP/iiwa_stack iiwa_description/urdf/iiwa14.urdf.xacro (commit 44f9d13c1b444d5dc9fd3e43ba60b7d3b2ea2bbb,
     robot_name=iiwa, hardware_interface=PositionJointInterface, origin 0 0 0) by substituting the macro;
     Gazebo and transmission blocks dropped. BSD 2-Clause, (c) 2016-2019 Salvatore Virga, Marco Esposito (see LICENSE-iiwa_stack). -->
<robot name="iiwa14">
  <link name="world"/>

    
    <!--joint between {parent} and link_0-->
    <joint name="world_iiwa_joint" type="fixed">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <parent link="world"/>
      <child link="iiwa_link_0"/>
    </joint>
    
    <link name="iiwa_link_0">
      <inertial>
        <origin xyz="-0.1 0 0.07" rpy="0 0 0"/>
        <mass value="5"/>
        <inertia ixx="0.05"  ixy="0"  ixz="0" iyy="0.06" iyz="0" izz="0.03" />
      </inertial>
      
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/visual/link_0.stl"/>
        </geometry>
        <material name="Grey"/>
      </visual>
      
      <collision>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/collision/link_0.stl"/>
        </geometry>
        <material name="Grey"/>
      </collision>
      
      <self_collision_checking>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <capsule radius="0.15" length="0.25"/>
        </geometry>
      </self_collision_checking>
      
    </link>
    
    <!-- joint between link_0 and link_1 -->
    <joint name="iiwa_joint_1" type="revolute">
      <parent link="iiwa_link_0"/>
      <child link="iiwa_link_1"/>
      <origin xyz="0 0 0.1575" rpy="0 0 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="-2.9670597283903604" upper="2.9670597283903604"
             effort="300" velocity="10" />
      <safety_controller soft_lower_limit="-2.9321531433504737"
                         soft_upper_limit="2.9321531433504737"
                         k_position="100"
                         k_velocity="2"/> 
      <dynamics damping="0.5"/>
    </joint>
    
    <link name="iiwa_link_1">
      <inertial>
        <origin xyz="0 -0.03 0.12" rpy="0 0 0"/>
        <mass value="4"/>
        <inertia ixx="0.1"  ixy="0"  ixz="0" iyy="0.09" iyz="0" izz="0.02" />
      </inertial>
      
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/visual/link_1.stl"/>
        </geometry>
        <material name="Orange"/>
      </visual>
      
      <collision>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/collision/link_1.stl"/>
        </geometry>
        <material name="Orange"/>
      </collision>
    </link>
    
    <!-- joint between link_1 and link_2 -->
    <joint name="iiwa_joint_2" type="revolute">
      <parent link="iiwa_link_1"/>
      <child link="iiwa_link_2"/>
      <origin xyz="0 0 0.2025" rpy="1.5707963267948966   0 3.141592653589793"/>
      <axis xyz="0 0 1"/>
      <limit lower="-2.0943951023931953" upper="2.0943951023931953"
             effort="300" velocity="10" />
      <safety_controller soft_lower_limit="-2.0594885173533086"
                         soft_upper_limit="2.0594885173533086"
                         k_position="100"
                         k_velocity="2"/> 
      <dynamics damping="0.5"/>
    </joint>
    
    <link name="iiwa_link_2">
      <inertial>
        <origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/>
        <mass value="4"/>
        <inertia ixx="0.05"  ixy="0"  ixz="0" iyy="0.018" iyz="0" izz="0.044" />
      </inertial>
      
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/visual/link_2.stl"/>
        </geometry>
        <material name="Orange"/>
      </visual>
      
      <collision>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/collision/link_2.stl"/>
        </geometry>
        <material name="Orange"/>
      </collision>
    </link>
    
    <!-- joint between link_2 and link_3 -->
    <joint name="iiwa_joint_3" type="revolute">
      <parent link="iiwa_link_2"/>
      <child link="iiwa_link_3"/>
      <origin xyz="0 0.2045 0" rpy="1.5707963267948966 0 3.141592653589793"/>
      <axis xyz="0 0 1"/>
      <limit lower="-2.9670597283903604" upper="2.9670597283903604"
             effort="300" velocity="10" />
      <safety_controller soft_lower_limit="-2.9321531433504737"
                         soft_upper_limit="2.9321531433504737"
                         k_position="100"
                         k_velocity="2"/> 
      <dynamics damping="0.5"/>
    </joint>
    
    <link name="iiwa_link_3">
      <inertial>
        <origin xyz="0 0.03 0.13" rpy="0 0 0"/>
        <mass value="3"/>
        <inertia ixx="0.08"  ixy="0"  ixz="0" iyy="0.075" iyz="0" izz="0.01" />
      </inertial>
      
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/visual/link_3.stl"/>
        </geometry>
        <material name="Orange"/>
      </visual>
      
      <collision>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/collision/link_3.stl"/>
        </geometry>
        <material name="Orange"/>
      </collision>
    </link>
    
    <!-- joint between link_3 and link_4 -->
    <joint name="iiwa_joint_4" type="revolute">
      <parent link="iiwa_link_3"/>
      <child link="iiwa_link_4"/>
      <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="-2.0943951023931953" upper="2.0943951023931953"
             effort="300" velocity="10" />
      <safety_controller soft_lower_limit="-2.0594885173533086"
                         soft_upper_limit="2.0594885173533086"
                         k_position="100"
                         k_velocity="2"/> 
      <dynamics damping="0.5"/>
    </joint>
    
    <link name="iiwa_link_4">
      <inertial>
        <origin xyz="0 0.067 0.034" rpy="0 0 0"/>
        <mass value="2.7"/>
        <inertia ixx="0.03"  ixy="0"  ixz="0" iyy="0.01" iyz="0" izz="0.029" />
      </inertial>
      
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/visual/link_4.stl"/>
        </geometry>
        <material name="Orange"/>
      </visual>
      
      <collision>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/collision/link_4.stl"/>
        </geometry>
        <material name="Orange"/>
      </collision>
    </link>
    
    <!-- joint between link_4 and link_5 -->
    <joint name="iiwa_joint_5" type="revolute">
      <parent link="iiwa_link_4"/>
      <child link="iiwa_link_5"/>
      <origin xyz="0 0.1845 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="-2.9670597283903604" upper="2.9670597283903604"
             effort="300" velocity="10" />
      <safety_controller soft_lower_limit="-2.9321531433504737"
                         soft_upper_limit="2.9321531433504737"
                         k_position="100"
                         k_velocity="2"/> 
      <dynamics damping="0.5"/>
    </joint>
    
    <link name="iiwa_link_5">
      <inertial>
        <origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/>
        <mass value="1.7"/>
        <inertia ixx="0.02"  ixy="0"  ixz="0" iyy="0.018" iyz="0" izz="0.005" />
      </inertial>
      
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/visual/link_5.stl"/>
        </geometry>
        <material name="Orange"/>
      </visual>
      
      <collision>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/collision/link_5.stl"/>
        </geometry>
        <material name="Orange"/>
      </collision>
    </link>
    
    <!-- joint between link_5 and link_6 -->
    <joint name="iiwa_joint_6" type="revolute">
      <parent link="iiwa_link_5"/>
      <child link="iiwa_link_6"/>
      <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="-2.0943951023931953" upper="2.0943951023931953"
             effort="300" velocity="10" />
      <safety_controller soft_lower_limit="-2.0594885173533086"
                         soft_upper_limit="2.0594885173533086"
                         k_position="100"
                         k_velocity="2"/> 
      <dynamics damping="0.5"/>
    </joint>
    
    <link name="iiwa_link_6">
      <inertial>
        <origin xyz="0 0.0006 0.0004" rpy="0 0 0"/>
        <mass value="1.8"/>
        <inertia ixx="0.005"  ixy="0"  ixz="0" iyy="0.0036" iyz="0" izz="0.0047" />
      </inertial>
      
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/visual/link_6.stl"/>
        </geometry>
        <material name="Orange"/>
      </visual>
      
      <collision>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/collision/link_6.stl"/>
        </geometry>
        <material name="Orange"/>
      </collision>
    </link>
    
    <!-- joint between link_6 and link_7 -->
    <joint name="iiwa_joint_7" type="revolute">
      <parent link="iiwa_link_6"/>
      <child link="iiwa_link_7"/>
      <origin xyz="0 0.081 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="-3.0543261909900763" upper="3.0543261909900763"
             effort="300" velocity="10" />
      <safety_controller soft_lower_limit="-3.01941960595019"
                         soft_upper_limit="3.01941960595019"
                         k_position="100"
                         k_velocity="2"/> 
      <dynamics damping="0.5"/>
    </joint>
    
    <link name="iiwa_link_7">
      <inertial>
        <origin xyz="0 0 0.02" rpy="0 0 0"/>
        <mass value="0.3"/>
        <inertia ixx="0.001"  ixy="0"  ixz="0" iyy="0.001" iyz="0" izz="0.001" />
      </inertial>
      
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/visual/link_7.stl"/>
        </geometry>
        <material name="Grey"/>
      </visual>
      
      <collision>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry>
          <mesh filename="package://iiwa_description/meshes/iiwa14/collision/link_7.stl"/>
        </geometry>
        <material name="Grey"/>
      </collision>
    </link>
    
    <joint name="iiwa_joint_ee" type="fixed">
      <parent link="iiwa_link_7"/>
      <child link="iiwa_link_ee"/>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
    </joint>
    
    <link name="iiwa_link_ee">
    </link>
    
    <!--Extensions -->
</robot>
