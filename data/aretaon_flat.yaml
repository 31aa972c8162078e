# Gait statistics of Aretaon asperrimus on the flat walkway (see README.md); a fit target.
source: data/aretaon_footfalls.csv, flat trials (hexapod stats --trials flat); speed
  from data/README.md
period_s: {mean: 0.7445, sd: 0.102}
swing_s: {mean: 0.287, sd: 0.0542}
stance_s: {mean: 0.4575, sd: 0.1059}
duty: {mean: 0.6145, sd: 0.0875}
ipsi_phase: {mean: 0.4586, sd: 0.0871}
contra_phase: {mean: 0.486, sd: 0.0908}
lag_slope: {mean: 0.2785}
lag_intercept_s: {mean: 0.1381, sd: 0.0766}
legs_in_swing:
  mean: [0.0541, 0.1662, 0.2094, 0.5654, 0.0049, 0.0, 0.0]
speed_mm_s: {mean: 40.7, sd: 4.0}
