# hexapod fit --target data/aretaon_footfalls.csv --trials flat --speed 40.7 --speed-from-target --ignore lag_slope,lag_intercept_s --seed 2 --starts 8 --generations 40: distance 6.581 -> 0.1369
/**:
  ros__parameters:
    dt_s: 0.005
    aep_mm: 10.0
    pep_mm: -10.0
    pep_limit_mm: -18.0
    min_stroke_mm: 5.0
    protraction_velocity_mm_s: 57.05296654335339
    retraction_ratio: 0.7133721954505713
    retraction_scale:
    - 1.0
    - 1.0
    - 1.0
    - 1.0
    - 1.0
    - 1.0
    m1_shift_mm: 14.62066677677772
    m1_contra_shift_mm: 7.284131878207363
    m2_shift_mm: 0.7551900909371341
    m2_onset_mm: 1.0
    m2_width_mm: 3.0
    m2_contra_strength:
    - 1.0
    - 1.0
    - 1.0
    m3_ipsi_gain: 1.9826647039825234
    m3_width: 0.15
    m3_inhibition: 0.3
    m3_contra_strength:
    - 1.0795014608555813
    - 0.005272158923499415
    - 0.4309465531722383
    contra_po_floor: 0.0
    targeting: true
    target_gap_mm: 2.0
    target_fixed_mm: 11.0
    segment_origin_mm:
    - 0.0
    - -20.0
    - -40.0
    foot_lateral_mm:
    - 20.0
    - 20.0
    - 20.0
    com_x_mm: -20.0
    update_order: synchronous
