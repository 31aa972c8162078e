# hexapod fit --target data/aretaon_footfalls.csv --trials flat --speed 40.7:4.0 --speed-from-target --vary-speed --starts 8 --generations 40 --seed 2: distance 5.123 -> 0.2546
/**:
  ros__parameters:
    dt_s: 0.005
    aep_mm: 10.0
    pep_mm: -10.0
    pep_limit_mm: -18.0
    min_stroke_mm: 5.0
    protraction_velocity_mm_s: 54.228834874042136
    retraction_ratio: 0.7505232243055618
    retraction_scale:
    - 1.0
    - 1.0
    - 1.0
    - 1.0
    - 1.0
    - 1.0
    m1_shift_mm: 12.005103142957427
    m1_contra_shift_mm: 2.3660587492734586
    m2_shift_mm: 7.808433633665013
    m2_onset_mm: 1.0
    m2_width_mm: 3.0
    m2_contra_strength:
    - 1.0
    - 1.0
    - 1.0
    m3_ipsi_gain: 0.5029641974056249
    m3_width: 0.15
    m3_inhibition: 0.3
    m3_contra_strength:
    - 0.37840672369929296
    - 2.0022787917470737
    - 2.929311757969856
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
