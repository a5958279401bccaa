#include "app/bus/json.hpp"

#include "accessibility/guide_voice.hpp"

namespace idog::app::msg {
namespace {

using nlohmann::json;

json Command(const nav::DriveCommand& c) {
  if (c.kind == nav::DriveCommand::Kind::kDirect)
    return {{"kind", "direct"}, {"right_mm_s", c.right_mm_s}, {"left_mm_s", c.left_mm_s}};
  return {{"kind", "drive"}, {"velocity_mm_s", c.velocity_mm_s}, {"radius_mm", c.radius_mm}};
}

}  // namespace

const char* ToString(User::Direction d) {
  switch (d) {
    case User::Direction::kForward:
      return "forward";
    case User::Direction::kBack:
      return "back";
    case User::Direction::kLeft:
      return "left";
    case User::Direction::kRight:
      return "right";
  }
  return "?";
}

json ToJson(const Vision& m) {
  json j = {{"t_us", m.t_us},
            {"frame", m.frame},
            {"found", m.found},
            {"confidence", m.confidence},
            {"ms", m.ms}};
  if (m.deviation) j["deviation"] = *m.deviation;
  if (m.found) j["vp"] = {m.vp_x, m.vp_y};
  if (!m.why.empty()) j["why"] = m.why;
  return j;
}

json ToJson(const Scan& m) {
  return {{"t_us", m.t_us},
          {"seq", m.seq},
          {"first_step", m.first_step},
          {"front_step", m.front_step},
          {"steps_per_revolution", m.steps_per_revolution},
          {"min_range_mm", m.min_range_mm},
          {"max_range_mm", m.max_range_mm},
          {"ranges_mm", m.ranges_mm}};
}

json ToJson(const Obstacles& m) {
  return {{"t_us", m.t_us}, {"seq", m.seq}, {"points", m.points.size()}};
}

json ToJson(const Drive& m) {
  return {{"t_us", m.t_us}, {"command", Command(m.command)}, {"manual", m.manual}};
}

json ToJson(const Base& m) {
  json j = {{"t_us", m.t_us},   {"ready", m.ready},           {"bump", m.bump},
            {"cliff", m.cliff}, {"wheel_drop", m.wheel_drop}, {"x_m", m.x_m},
            {"y_m", m.y_m},     {"yaw_rad", m.yaw_rad},       {"simulated", m.simulated}};
  if (m.battery_percent) j["battery_percent"] = *m.battery_percent;
  return j;
}

json ToJson(const User& m) {
  json j = {{"t_us", m.t_us}, {"source", m.source}};
  if (m.kind == User::Kind::kManual) {
    j["manual"] = ToString(m.direction);
  } else {
    j["action"] = access::ToString(m.action);
  }
  return j;
}

json ToJson(const Status& m) {
  json j = {{"t_us", m.t_us},
            {"state", nav::ToString(m.state)},
            {"set_speed_mps", m.set_speed_mps},
            {"speed_mps", m.speed_mps},
            {"heading_error_rad", m.heading_error_rad},
            {"curvature_per_m", m.curvature_per_m},
            {"envelope_points", m.envelope_points},
            {"single_file", m.single_file}};
  if (m.reason) j["reason"] = access::ReasonWords(*m.reason);
  if (m.transition) {
    j["transition"] = {{"from", nav::ToString(m.transition->from)},
                       {"to", nav::ToString(m.transition->to)},
                       {"reason", access::ReasonWords(m.transition->reason)}};
  }
  return j;
}

json ToJson(const Speech& m) {
  if (m.kind == Speech::Kind::kEarcon) return {{"t_us", m.t_us}, {"earcon", m.earcon}};
  return {{"t_us", m.t_us},
          {"say", m.announcement.text},
          {"priority", static_cast<int>(m.announcement.priority)},
          {"topic", m.announcement.topic}};
}

json ToJson(const Haptic& m) { return {{"t_us", m.t_us}, {"cue", access::ToString(m.cue)}}; }

json ToJson(const Handle& m) {
  return {{"t_us", m.t_us}, {"connected", m.connected}, {"device", m.device}};
}

json ToJson(const Event& m) {
  return {{"t_us", m.t_us},
          {"module", m.module},
          {"text", m.text},
          {"priority", static_cast<int>(m.level)}};  // journald's: 2 critical ... 7 debug.
}

}  // namespace idog::app::msg
