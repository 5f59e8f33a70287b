# Parameters of the shared_control node (ros2 launch intent_disambiguation_ros
# shared_control.launch.py params_file:=this file).
shared_control:
  ros__parameters:
    robot: point            # point or mico
    space: r2               # r2, r3, se2, se3 (point robots)
    # Goal poses, flat: 2 numbers each in R2 (x y), 3 in R3 and SE(2)
    # (x y heading), 12 in SE(3) and for the MICO (x y z, rotation row by row).
    goals: [0.5, 0.3, 0.5, -0.3, -0.4, 0.4]
    # The mode set: zero-based dimensions, -1 between modes ({[x], [y]}).
    modes: [0, -1, 1]
    scheme: KL              # GRD, ENT, ENT-MAX, KL, HEU, ADA
    inference: dnf          # confidence, bayes, dnf (point robots)
    user_input: twist       # twist (user/cmd_vel) or joy (user/joy)
    joy_axes: [0, 1]        # the Joy axis of each dimension
    joy_scale: 0.2          # command at full deflection (the interface limit)
    mode_button: -1         # Joy button that steps the mode (-1: none)
    joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
    rate_hz: 10.0           # tick rate; the controller's dt is 0.1 s
    config_json: ""         # host-sim configuration keys as JSON, e.g. {"controller": {"select_every": 4}}
