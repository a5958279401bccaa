// Everything iDog says, in one catalogue (English by default). A caregiver can translate or
// reword any message with a TOML file of `name = "text"` lines; unknown names and wrong types
// are errors with their line. Texts may hold placeholders filled at the time of speaking:
// {reason}, {speed}, {percent}, {device}, {devices}, {count}, {detail}, {place}, {metres},
// {index}.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace idog::access {

enum class MessageId {
  kReady,
  kGuiding,
  kPaused,
  kStopped,
  kStoppedBecause,
  kResumed,
  kObstacleAhead,
  kObstacleLeft,
  kObstacleRight,
  kPathClear,
  kGoingAroundLeft,
  kGoingAroundRight,
  kWaitingToPass,
  kNoRoomToPass,
  kNarrowWay,
  kSingleFile,
  kBesideAgain,
  kTestMode,
  kBlocked,
  kPathLost,
  kPathFound,
  kDeviceLost,
  kDeviceBack,
  kBattery,
  kBatteryLow,
  kFaster,
  kSlower,
  kSpeedLimit,
  kStatus,
  kMuted,
  kUnmuted,
  kMotorsReleased,
  kWhyNothing,
  kWhy,
  kSelftestPassed,
  kSelftestFailed,
  kConfigInvalid,
  kConfigMissing,
  kBump,
  kCliff,
  kWheelDrop,
  kFault,
  // Junctions and turns (issue 13).
  kOpeningLeft,
  kOpeningRight,
  kNextLeft,
  kNextRight,
  kTurnCancelled,
  kTurningLeft,
  kTurningRight,
  kTurningAround,
  kCorridorEnds,
  // Commands from the live view (issue 16): said, so that the user knows who acted.
  kWebStopped,
  kWebStarted,
  kWebPaused,
  kWebSpeed,
  kWebTuned,
  // The devices, as the user hears them named, and what is said of them
  // (accessibility/device_voice.hpp).
  kDeviceCamera,
  kDeviceLaser,
  kDeviceBase,
  kDeviceHandle,
  kDeviceNotAnswering,
  kDeviceStillNotAnswering,
  kDevicesNotAnswering,
  kDevicesStillNotAnswering,
  kDeviceWorks,
  kDeviceNotWorking,
  kBatteryUnknown,
  // Where iDog is on the building's floor plan (issue 45).
  kLocalized,
  kNotLocalized,
  // Going to a place (issue 45).
  kGoingTo,
  kGoingToOnceLocalized,
  kPlaceUnknown,
  kNoWayTo,
  kTurnLeftAhead,
  kTurnRightAhead,
  kTurnAroundFirst,
  kAnotherWay,
  kArrived,
  kPlaceOffered,
  kNoPlaces,
  kNoPlaceOffered,
  kPlaceIsAhead,
  kPlaceIsBehind,
  kPlaceIsLeft,
  kPlaceIsRight,
  kHere,
  kWhereUnknown,
};

const char* Name(MessageId id);
std::vector<MessageId> AllMessages();

class MessageCatalogue {
 public:
  static MessageCatalogue English();
  // Replaces texts from a TOML file; returns the errors ("FILE:LINE: ..."), empty when all is well.
  // A message file is a page of sentences; anything larger than this is not one.
  static constexpr std::uintmax_t kMaxMessageFileBytes = 256 * 1024;
  std::vector<std::string> LoadOverrides(const std::string& path);
  std::vector<std::string> ParseOverrides(const std::string& toml_text, const std::string& source);

  const std::string& Text(MessageId id) const { return texts_.at(id); }
  // The text with its placeholders filled; unknown placeholders are left as they are.
  std::string Format(MessageId id, const std::map<std::string, std::string>& values = {}) const;

 private:
  std::map<MessageId, std::string> texts_;
};

}  // namespace idog::access
