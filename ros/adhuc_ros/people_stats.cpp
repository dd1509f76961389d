// adhuc_people_stats: what a node's ~people topic delivers (docs/ros.md):
//   adhuc_people_stats TOPIC [--idle-s S]
// Listens until no message has come for S seconds (default 5) after the
// first, then prints one line of JSON: messages, published frames/s, frames
// received and dropped by the node, and latency percentiles: the node's own
// (arrival of the depth image to publication, People.latency_ms) and from
// the image's stamp to this listener's receipt in ROS time (meaningful live,
// or under rosbag play --clock with /use_sim_time true). C++17 (ROS 1).
#include <adhuc_msgs/People.h>
#include <ros/ros.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "adhuc_people_stats", ros::init_options::AnonymousName);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0].rfind("--", 0) == 0) {
    std::fprintf(stderr, "usage: adhuc_people_stats TOPIC [--idle-s S]\n");
    return 64;
  }
  double idleS = 5;
  for (std::size_t i = 1; i + 1 < args.size(); ++i)
    if (args[i] == "--idle-s") idleS = std::atof(args[i + 1].c_str());
  ros::NodeHandle nh;
  std::vector<double> nodeMs, stampMs;
  adhuc_msgs::People last;
  ros::WallTime first, latest;
  std::size_t n = 0;
  auto sub = nh.subscribe<adhuc_msgs::People>(args[0], 1000, [&](const adhuc_msgs::People::ConstPtr& m) {
    const ros::WallTime now = ros::WallTime::now();
    if (n++ == 0) first = now;
    latest = now;
    nodeMs.push_back(m->latency_ms);
    stampMs.push_back((ros::Time::now() - m->header.stamp).toSec() * 1000.0);
    last = *m;
  });
  while (ros::ok()) {
    ros::spinOnce();
    if (n > 0 && (ros::WallTime::now() - latest).toSec() > idleS) break;
    ros::WallDuration(0.01).sleep();
  }
  const double span = n > 1 ? (latest - first).toSec() : 0;
  std::printf(
      "{\"topic\": \"%s\", \"messages\": %zu, \"published_fps\": %.2f, \"frames_received\": %llu, "
      "\"frames_dropped\": %llu, \"frames_skipped\": %llu, \"node_latency_ms\": {\"median\": %.1f, "
      "\"p99\": %.1f}, \"stamp_to_receipt_ms\": {\"median\": %.1f, \"p99\": %.1f}}\n",
      args[0].c_str(), n, span > 0 ? double(n - 1) / span : 0.0, (unsigned long long)last.frames_received,
      (unsigned long long)last.frames_dropped, (unsigned long long)last.frames_skipped,
      percentile(nodeMs, 0.5), percentile(nodeMs, 0.99), percentile(stampMs, 0.5), percentile(stampMs, 0.99));
  return n > 0 ? 0 : 1;
}
