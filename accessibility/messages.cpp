#include "accessibility/messages.hpp"

#include "devices/common/small_file.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

namespace idog::access {
namespace {

struct Entry {
  MessageId id;
  const char* name;
  const char* english;
};

// The default English catalogue: short, plain, the important word first.
const Entry kEntries[] = {
    {MessageId::kReady, "ready", "iDog is ready. Click the big button to start."},
    {MessageId::kGuiding, "guiding", "Guiding."},
    {MessageId::kPaused, "paused", "Paused."},
    {MessageId::kStopped, "stopped", "Stopped."},
    {MessageId::kStoppedBecause, "stopped_because", "Stopped: {reason}."},
    {MessageId::kResumed, "resumed", "Going again."},
    {MessageId::kObstacleAhead, "obstacle_ahead", "Obstacle ahead."},
    {MessageId::kObstacleLeft, "obstacle_left", "Obstacle on the left."},
    {MessageId::kObstacleRight, "obstacle_right", "Obstacle on the right."},
    {MessageId::kPathClear, "path_clear", "The way is clear."},
    {MessageId::kGoingAroundLeft, "going_around_left", "Going around something on the left."},
    {MessageId::kGoingAroundRight, "going_around_right", "Going around something on the right."},
    {MessageId::kWaitingToPass, "waiting_to_pass", "Waiting for someone to pass."},
    {MessageId::kNoRoomToPass, "no_room_to_pass",
     "Something is in the way, with no room to pass. Waiting."},
    {MessageId::kNarrowWay, "narrow_way", "A narrow way. Going slowly."},
    {MessageId::kSingleFile, "single_file", "Narrow way. Follow behind me."},
    {MessageId::kBesideAgain, "beside_again", "You can walk beside me again."},
    {MessageId::kTestMode, "test_mode",
     "Test mode, with a simulated {device}. Keep the robot's wheels off the floor."},
    {MessageId::kBlocked, "blocked", "The way is blocked. Stopped."},
    {MessageId::kPathLost, "path_lost", "I cannot see the corridor. Stopped."},
    {MessageId::kPathFound, "path_found", "Corridor found again."},
    {MessageId::kDeviceLost, "device_lost", "The {device} is not working. Stopped."},
    {MessageId::kDeviceBack, "device_back", "The {device} is back."},
    {MessageId::kBattery, "battery", "Battery {percent} percent."},
    {MessageId::kBatteryLow, "battery_low", "Battery low, {percent} percent. Please charge soon."},
    {MessageId::kFaster, "faster", "Faster, {speed}."},
    {MessageId::kSlower, "slower", "Slower, {speed}."},
    {MessageId::kSpeedLimit, "speed_limit", "That is the limit, {speed}."},
    {MessageId::kStatus, "status", "{state} Speed {speed}. {battery}"},
    {MessageId::kMuted, "muted", "Speech off."},
    {MessageId::kUnmuted, "unmuted", "Speech on."},
    {MessageId::kMotorsReleased, "motors_released", "Motors released. You can push me."},
    {MessageId::kWhyNothing, "why_nothing", "I have not stopped."},
    {MessageId::kWhy, "why", "I stopped because {reason}."},
    {MessageId::kSelftestPassed, "selftest_passed", "Self test passed. {detail}"},
    {MessageId::kSelftestFailed, "selftest_failed", "Self test: something is wrong. {detail}"},
    {MessageId::kConfigInvalid, "config_invalid",
     "The settings file has errors. iDog will not move."},
    {MessageId::kConfigMissing, "config_missing",
     "The settings file is missing. iDog will not move."},
    {MessageId::kBump, "bump", "I bumped into something. Stopped."},
    {MessageId::kCliff, "cliff", "Step or drop ahead. Stopped."},
    {MessageId::kWheelDrop, "wheel_drop", "I have been lifted. Stopped."},
    {MessageId::kFault, "fault", "Something is wrong: {reason}. Stopped."},
    {MessageId::kOpeningLeft, "opening_left", "Opening on the left."},
    {MessageId::kOpeningRight, "opening_right", "Opening on the right."},
    {MessageId::kNextLeft, "next_left", "Next left."},
    {MessageId::kNextRight, "next_right", "Next right."},
    {MessageId::kTurnCancelled, "turn_cancelled", "Straight on."},
    {MessageId::kTurningLeft, "turning_left", "Turning left."},
    {MessageId::kTurningRight, "turning_right", "Turning right."},
    {MessageId::kTurningAround, "turning_around", "Turning around."},
    {MessageId::kTurnRoundFurtherOn, "turn_round_further_on",
     "There is no room here to turn round with you: a little further on."},
    {MessageId::kNoRoomToTurn, "no_room_to_turn",
     "There is no room to turn round with you here. Stopped."},
    {MessageId::kCorridorEnds, "corridor_ends", "The corridor ends. Left or right?"},
    {MessageId::kWebStopped, "web_stopped", "Stopped from the web page."},
    {MessageId::kWebStarted, "web_started", "Starting, from the web page."},
    {MessageId::kWebPaused, "web_paused", "Paused from the web page."},
    {MessageId::kWebSpeed, "web_speed", "Speed changed from the web page."},
    {MessageId::kWebTuned, "web_tuned", "Settings changed from the web page."},
    {MessageId::kDeviceCamera, "device_camera", "camera"},
    {MessageId::kDeviceLaser, "device_laser", "laser"},
    {MessageId::kDeviceBase, "device_base", "robot base"},
    {MessageId::kDeviceHandle, "device_handle", "handle"},
    {MessageId::kDeviceNotAnswering, "device_not_answering",
     "The {device} is not answering. Check its cable."},
    {MessageId::kDeviceStillNotAnswering, "device_still_not_answering",
     "The {device} is still not answering."},
    {MessageId::kDevicesNotAnswering, "devices_not_answering",
     "Not answering: {devices}. Check their cables."},
    {MessageId::kDevicesStillNotAnswering, "devices_still_not_answering",
     "Still not answering: {devices}."},
    {MessageId::kDeviceWorks, "device_works", "The {device} works."},
    {MessageId::kDeviceNotWorking, "device_not_working", "The {device} is not working."},
    {MessageId::kBatteryUnknown, "battery_unknown", "Battery level unknown."},
    {MessageId::kLocalized, "localized", "I know where I am on the floor plan."},
    {MessageId::kGoingTo, "going_to", "Going to {place}, {metres} metres."},
    {MessageId::kGoingToOnceLocalized, "going_to_once_localized",
     "I will take you to {place} as soon as I know where I am."},
    {MessageId::kPlaceUnknown, "place_unknown", "I do not know a place called {place}."},
    {MessageId::kNoWayTo, "no_way_to", "I cannot find a way to {place}."},
    {MessageId::kTurnLeftAhead, "turn_left_ahead", "In {metres} metres, turning left."},
    {MessageId::kTurnRightAhead, "turn_right_ahead", "In {metres} metres, turning right."},
    {MessageId::kTurnAroundFirst, "turn_around_first", "The way is behind us: turning around."},
    {MessageId::kAnotherWay, "another_way", "Taking another way to {place}."},
    {MessageId::kArrived, "arrived", "You have arrived at {place}."},
    {MessageId::kPlaceOffered, "place_offered",
     "{place}, {index} of {count}. Click right twice to go there."},
    {MessageId::kNoPlaces, "no_places", "There are no named places on the floor plan."},
    {MessageId::kNoPlaceOffered, "no_place_offered",
     "Hold the right button to hear the places, then click it twice to go."},
    {MessageId::kPlaceIsAhead, "place_is_ahead", "{place} is {metres} metres ahead."},
    {MessageId::kPlaceIsBehind, "place_is_behind", "{place} is {metres} metres behind you."},
    {MessageId::kPlaceIsLeft, "place_is_left", "{place} is {metres} metres to your left."},
    {MessageId::kPlaceIsRight, "place_is_right", "{place} is {metres} metres to your right."},
    {MessageId::kHere, "here", "You are at {place}."},
    {MessageId::kWhereUnknown, "where_unknown", "I do not know yet where I am on the floor plan."},
    {MessageId::kNotLocalized, "not_localized",
     "I am not sure where I am on the floor plan. I guide you along the corridor; you choose "
     "the turns."},
    {MessageId::kReasonUserStart, "reason_user_start", "you asked me to start"},
    {MessageId::kReasonAutostart, "reason_autostart", "I was set to start by myself"},
    {MessageId::kReasonUserStop, "reason_user_stop", "you asked me to stop"},
    {MessageId::kReasonObstacleAhead, "reason_obstacle_ahead", "there is an obstacle ahead"},
    {MessageId::kReasonPathClear, "reason_path_clear", "the way is clear"},
    {MessageId::kReasonBlocked, "reason_blocked", "the way is blocked"},
    {MessageId::kReasonPathLost, "reason_path_lost", "I cannot see the corridor"},
    {MessageId::kReasonPathFound, "reason_path_found", "I can see the corridor again"},
    {MessageId::kReasonBumper, "reason_bumper", "I bumped into something"},
    {MessageId::kReasonCliff, "reason_cliff", "there is a step or a drop ahead"},
    {MessageId::kReasonWheelDrop, "reason_wheel_drop", "I have been lifted"},
    {MessageId::kReasonCameraStale, "reason_camera_stale", "the camera stopped working"},
    {MessageId::kReasonLidarStale, "reason_lidar_stale", "the laser scanner stopped working"},
    {MessageId::kReasonBaseStale, "reason_base_stale", "the wheels stopped answering"},
    {MessageId::kReasonRecovered, "reason_recovered",
     "a problem was fixed, and I am waiting for you"},
    {MessageId::kReasonCorridorEnds, "reason_corridor_ends",
     "the corridor ends here, and I am waiting to be told left or right"},
    {MessageId::kReasonNoRoomToTurn, "reason_no_room_to_turn",
     "there is no room to turn round here with you beside me"},
    {MessageId::kReasonWaitingForPerson, "reason_waiting_for_person",
     "someone is in the way, and I am waiting for them to pass"},
    {MessageId::kReasonWaitingNoRoom, "reason_waiting_no_room",
     "something is in the way, and there is no room to go round it"},
    {MessageId::kDecimalMark, "decimal_mark", "."},
    {MessageId::kSpeedWords, "speed_words", "{value} metres a second"},
    {MessageId::kListAnd, "list_and", "{list} and {last}"},
    {MessageId::kDeviceController, "device_controller", "guide controller"},
    {MessageId::kCheckSound, "check_sound", "sound"},
    {MessageId::kCheckVision, "check_vision", "corridor finder"},
    {MessageId::kCheckGuide, "check_guide", "guide"},
    {MessageId::kCheckView, "check_view", "web page"},
    {MessageId::kCheckLink, "check_link", "link between the robot's computers"},
    {MessageId::kSelftestIntro, "selftest_intro", "This is the iDog self test."},
    {MessageId::kLouder, "louder", "Louder."},
    {MessageId::kQuieter, "quieter", "Quieter."},
    {MessageId::kLoudest, "loudest", "That is as loud as I go."},
    {MessageId::kQuietest, "quietest", "That is as quiet as I go."},
};

}  // namespace

const char* Name(MessageId id) {
  for (const Entry& e : kEntries) {
    if (e.id == id) return e.name;
  }
  return "?";
}

std::optional<MessageId> FindMessage(const std::string& name) {
  for (const Entry& e : kEntries) {
    if (name == e.name) return e.id;
  }
  return std::nullopt;
}

std::vector<std::string> Placeholders(const std::string& text) {
  std::vector<std::string> names;
  for (std::size_t open = text.find('{'); open != std::string::npos;
       open = text.find('{', open + 1)) {
    const std::size_t close = text.find('}', open);
    if (close == std::string::npos) break;
    const std::string name = text.substr(open + 1, close - open - 1);
    if (!name.empty() &&
        name.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") == std::string::npos &&
        std::find(names.begin(), names.end(), name) == names.end()) {
      names.push_back(name);
    }
  }
  return names;
}

std::vector<MessageId> AllMessages() {
  std::vector<MessageId> all;
  for (const Entry& e : kEntries) all.push_back(e.id);
  return all;
}

MessageCatalogue MessageCatalogue::English() {
  MessageCatalogue c;
  for (const Entry& e : kEntries) c.texts_[e.id] = e.english;
  return c;
}

std::vector<std::string> MessageCatalogue::ParseOverrides(const std::string& text,
                                                          const std::string& source,
                                                          std::vector<MessageId>* set) {
  std::vector<std::string> errors;
  toml::table t;
  try {
    t = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    errors.push_back(source + ":" + std::to_string(e.source().begin.line) + ": " +
                     std::string(e.description()));
    return errors;
  }
  std::vector<std::pair<int, std::string>> problems;  // With their lines, said in file order.
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    const Entry* entry = nullptr;
    for (const Entry& e : kEntries) {
      if (key == e.name) entry = &e;
    }
    const int line = static_cast<int>(v.source().begin.line);
    const std::string where = source + ":" + std::to_string(line) + ": ";
    const auto problem = [&](const std::string& what) {
      problems.emplace_back(line, where + what);
    };
    if (!entry) {
      problem("'" + key + "' is not a message name");
      continue;
    }
    const auto* s = v.as_string();
    if (!s || s->get().empty()) {
      problem("'" + key + "' must be a non-empty string");
      continue;
    }
    std::string unknown;
    const std::vector<std::string> has = Placeholders(entry->english);
    for (const std::string& p : Placeholders(s->get())) {
      if (std::find(has.begin(), has.end(), p) == has.end()) unknown += " {" + p + "}";
    }
    if (!unknown.empty()) {
      std::string known;
      for (const std::string& p : has) known += " {" + p + "}";
      problem(
          "'" + key + "' has" + unknown + ", which it cannot be given (" +
          (known.empty() ? std::string("it has no placeholders") : "its placeholders:" + known) +
          ")");
      continue;
    }
    // Each good line counts, whatever else the file holds: one misspelt name must not leave
    // the user hearing the language beneath.
    texts_[entry->id] = s->get();
    if (set) set->push_back(entry->id);
  }
  std::stable_sort(problems.begin(), problems.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [line, what] : problems) errors.push_back(std::move(what));
  return errors;
}

std::vector<std::string> MessageCatalogue::LoadOverrides(const std::string& path,
                                                         std::vector<MessageId>* set) {
  std::string why;
  const auto text = devices::ReadSmallFile(path, kMaxMessageFileBytes, "message file", &why);
  if (!text) return {why};
  return ParseOverrides(*text, path, set);
}

std::string MessageCatalogue::Number(double value, int decimals) const {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 6), value);
  std::string s = buf;
  const std::size_t dot = s.find('.');
  if (dot == std::string::npos) return s;
  while (s.back() == '0') s.pop_back();  // "0.40" is said "0.4"; "1.00" is "1".
  if (s.back() == '.') return s.substr(0, dot);
  return s.substr(0, dot) + Text(MessageId::kDecimalMark) + s.substr(dot + 1);
}

std::string MessageCatalogue::List(const std::vector<std::string>& items) const {
  if (items.empty()) return "";
  if (items.size() == 1) return items[0];
  std::string head;
  for (std::size_t i = 0; i + 1 < items.size(); ++i) head += (i ? ", " : "") + items[i];
  return Format(MessageId::kListAnd, {{"list", head}, {"last", items.back()}});
}

std::string MessageCatalogue::Format(MessageId id,
                                     const std::map<std::string, std::string>& values) const {
  const std::string& text = Text(id);
  std::string out = text;
  for (const auto& [k, v] : values) {
    const std::string key = "{" + k + "}";
    for (std::size_t p = out.find(key); p != std::string::npos; p = out.find(key, p + v.size())) {
      out.replace(p, key.size(), v);
    }
  }
  // A sentence that begins with what fills it begins with a capital ("la cámara no responde."
  // is "La cámara no responde."); a piece of one (a list, a speed) is left as it is.
  const bool sentence = !text.empty() && text.front() == '{' &&
                        (text.back() == '.' || text.back() == '?' || text.back() == '!');
  if (sentence && !out.empty() && out.front() >= 'a' && out.front() <= 'z') {
    out.front() = static_cast<char>(out.front() - 'a' + 'A');
  }
  return out;
}

}  // namespace idog::access
