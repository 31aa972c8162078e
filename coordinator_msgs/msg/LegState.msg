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
# The coordination of the tick that made this state: the threshold shifts the leg applied,
# one field per mechanism and sender (the senders are the leg's neighbours in the topology:
# rostral, caudal, contralateral; see MODEL.md). Positive PEP shifts excite (earlier
# lift-off), negative ones inhibit. Mechanism numbers follow Dean & Cruse: 1 inhibition
# during swing, 2 excitation at stance start, 3 ipsilateral position-dependent excitation,
# 4 contralateral triangle excitation, 5 targeting (the AEP above). In a state no tick made
# (tick 0, or the current tick repeated while the leg waits) `stepped` is false, no
# neighbour is present, every shift is 0 and pep_unclamped_mm is NaN.
bool stepped                # true: a model tick made this state and the fields below
bool rostral_present        # false while that neighbour is absent (timed out) or missing
bool caudal_present
bool contra_present
float64 m1_caudal_mm        # mechanism 1 from the caudal leg (<= 0)
float64 m2_caudal_mm        # mechanism 2 from the caudal leg (>= 0)
float64 m3_rostral_mm       # mechanism 3 from the rostral leg
float64 m1_contra_mm        # mechanism 1 (contralateral version) from the partner (<= 0)
float64 m2_contra_mm        # mechanism 2 (contralateral version) from the partner (>= 0)
float64 m4_contra_mm        # mechanism 4 from the partner (>= 0)
float64 pep_unclamped_mm    # intrinsic PEP plus all shifts, before the min-stroke clamp
