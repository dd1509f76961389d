# Every person of one frame (docs/ros.md): published by adhuc_node on ~people.
std_msgs/Header header      # the depth image's stamp and frame_id
int64 frame                 # the frame's number: depth images received before it
string[] activities         # the model's activities (Person.scores follow this order)
Person[] people             # the people in view first, then tentative and lost tracks
uint64 frames_received      # so far
uint64 frames_dropped       # so far: not processed because the engine was behind
uint64 frames_skipped       # so far: refused (bad encoding, size, intrinsics), logged
float64 process_ms          # this frame's time in the engine
float64 latency_ms          # from the depth image's arrival to this message
