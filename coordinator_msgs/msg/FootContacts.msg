# Ground contact of every foot of a (simulated or real) hexapod at one instant. The three
# arrays have one entry per leg, in the order of `legs` (L1 L2 L3 R1 R2 R3 by default).
std_msgs/Header header            # stamp = time of the physics state; frame_id = "base_link"
string[] legs                     # leg names, one of L1 L2 L3 R1 R2 R3 each
bool[] contact                    # true while the foot touches the ground
float64[] normal_force_n          # N, total normal force of the foot's ground contacts (>= 0)
