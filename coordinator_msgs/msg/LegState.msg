uint8 STANCE=0
uint8 SWING=1
std_msgs/Header header      # stamp = time of this state; frame_id = "leg_<ID>"
string leg                  # one of L1 L2 L3 R1 R2 R3
uint64 tick                 # index of the model tick this state belongs to (0 = initial state)
uint8 phase                 # STANCE or SWING
float64 position            # mm, leg's own frame, forward positive
float64 velocity            # mm/s, signed: negative in stance (retraction), positive in swing
float64 retraction_velocity # mm/s, the leg's current stance speed input (vr > 0)
float64 protraction_velocity # mm/s, the leg's swing speed input (vp > 0)
float64 retracted_distance  # mm retracted since the last touch-down (0 in swing)
float64 pep_threshold       # mm, effective PEP used this tick
float64 aep_threshold       # mm, effective AEP used this tick
