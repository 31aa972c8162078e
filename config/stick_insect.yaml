# Dean & Cruse leg-coordination model: the defaults of MODEL.md, as a ROS 2 params file.
# Read by every leg node (`--params-file config/stick_insect.yaml`) and by the reference
# simulator (`Params.from_yaml`). Units are in the names. Per-node sections (`leg_L1:` ...)
# may add node settings such as initial_position / initial_phase.
/**:
  ros__parameters:
    dt_s: 0.005
    aep_mm: 10.0
    pep_mm: -10.0
    pep_limit_mm: -18.0
    min_stroke_mm: 5.0
    protraction_velocity_mm_s: 100.0
    retraction_ratio: 0.5
    retraction_scale: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]   # L1 L2 L3 R1 R2 R3
    m1_shift_mm: 8.0
    m1_contra_shift_mm: 0.0
    m2_shift_mm: 4.0
    m2_onset_mm: 1.0
    m2_width_mm: 3.0
    m2_contra_strength: [1.0, 1.0, 1.0]                # front middle rear
    m3_ipsi_gain: 0.5
    m3_width: 0.15
    m3_inhibition: 0.3
    m3_contra_strength: [1.0, 0.5, 0.25]               # front middle rear (Fig. 5a)
    contra_po_floor: 0.0
    targeting: true
    target_gap_mm: 2.0
    target_fixed_mm: 11.0
    segment_origin_mm: [0.0, -20.0, -40.0]
    foot_lateral_mm: [20.0, 20.0, 20.0]
    com_x_mm: -20.0
    update_order: synchronous
