# A complete admittance_controller parameter file as a rig running the exported impedance would
# keep it: the rig's own names in place of the export's placeholders, every optional parameter
# written out. Written for these tests (the positive case of the validator).
controller_manager:
  ros__parameters:
    update_rate: 1000
    umbilical_admittance:
      type: "admittance_controller/AdmittanceController"

umbilical_admittance:
  ros__parameters:
    joints: ["leg_1_joint", "leg_2_joint", "leg_3_joint", "leg_4_joint", "leg_5_joint", "leg_6_joint"]
    command_joints: []
    command_interfaces: ["position"]
    state_interfaces: ["position", "velocity"]
    chainable_command_interfaces: ["position", "velocity"]
    kinematics:
      plugin_name: "hexapod_kinematics/HexapodKinematics"
      plugin_package: "hexapod_kinematics"
      base: "platform_base"
      tip: "connector_face"
      alpha: 0.01
    ft_sensor:
      name: "force_plate"
      frame:
        id: "force_plate_link"
      filter_coefficient: 1.0
    control:
      frame:
        id: "port_axis"
    fixed_world_frame:
      frame:
        id: "world"
    gravity_compensation:
      frame:
        id: "force_plate_link"
      CoG:
        pos: [0.25, 0.0, 0.0]
        force: 2354.4
    admittance:
      selected_axes: [true, true, true, true, true, true]
      mass: [5.0, 5.0, 5.0, 20.0, 20.0, 20.0]
      damping_ratio: [23.19801989216667, 15.777479891066449, 23.19801989216667, 8.429771321802132, 8.429771321802132, 8.429771321802132]
      stiffness: [2000.0, 4000.0, 2000.0, 200.0, 200.0, 200.0]
      joint_damping: 0.0
    enable_parameter_update_without_reactivation: false
