# Threshold shifts that one receiving leg applied in one tick, one field per mechanism and sender.
# Positive PEP shifts excite (earlier lift-off), negative ones inhibit. Mechanism numbers follow
# Dean & Cruse (see MODEL.md): 1 inhibition during swing, 2 excitation at stance start,
# 3 ipsilateral position-dependent excitation, 4 contralateral triangle excitation, 5 targeting.
std_msgs/Header header            # stamp = time of the tick; frame_id = "leg_<ID>"
string leg                        # receiving leg, one of L1 L2 L3 R1 R2 R3
uint64 tick                       # model tick these shifts were used in
string rostral_leg                # sender names ("" where the receiver has no such neighbour)
string caudal_leg
string contra_leg
bool rostral_present              # false while that neighbour is absent (timed out): neutral
bool caudal_present
bool contra_present
float64 m1_caudal_mm              # mechanism 1 from the caudal leg (<= 0)
float64 m2_caudal_mm              # mechanism 2 from the caudal leg (>= 0)
float64 m3_rostral_mm             # mechanism 3 from the rostral leg
float64 m1_contra_mm              # mechanism 1 (contralateral version) from the partner (<= 0)
float64 m2_contra_mm              # mechanism 2 (contralateral version) from the partner (>= 0)
float64 m4_contra_mm              # mechanism 4 from the partner (>= 0)
float64 pep_unclamped_mm          # intrinsic PEP plus all shifts, before the min-stroke clamp
float64 pep_threshold             # mm, effective PEP after the clamp (as in LegState)
float64 aep_threshold             # mm, effective AEP (mechanism 5 target, or the intrinsic AEP)
