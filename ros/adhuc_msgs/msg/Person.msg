# One person the engine tracks (docs/ros.md).
int32 id
string state                # tentative, confirmed or lost
bool in_view                # confirmed and seen this frame: box, center and activity are set
int32 box_x                 # pixels of the depth image
int32 box_y
int32 box_width
int32 box_height
geometry_msgs/Point center  # metres, in header.frame_id (the depth camera's optical frame)
string activity             # the model's activity; empty: no decision yet
float64[] scores            # SVM decision value per People.activities
int32 window_features       # the features the decision was taken over
float64 window_fill         # how much of the window they span, 0-1
