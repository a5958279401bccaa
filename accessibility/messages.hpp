// Everything iDog says, in one catalogue (English built in). A language is a TOML file of
// `name = "text"` lines (share/idog/lang/LANG.toml, lang/en.toml the template listing every name),
// and a caregiver can reword any message with a file of their own over it. A name the file
// leaves out keeps the text beneath it (the language's, else the English), message by message;
// unknown names, wrong types and placeholders the message does not have are errors with their
// line, and the rest of the file still applies. Texts may hold placeholders filled at the time
// of speaking: {reason}, {speed}, {value}, {percent}, {device}, {devices}, {count}, {detail},
// {place}, {metres}, {index}, {state}, {battery}, {list}, {last}.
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
  kTurnRoundFurtherOn,
  kNoRoomToTurn,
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
  // The words that fill {reason}: why iDog stopped or started (accessibility/guide_voice.hpp).
  kReasonUserStart,
  kReasonAutostart,
  kReasonUserStop,
  kReasonObstacleAhead,
  kReasonPathClear,
  kReasonBlocked,
  kReasonPathLost,
  kReasonPathFound,
  kReasonBumper,
  kReasonCliff,
  kReasonWheelDrop,
  kReasonCameraStale,
  kReasonLidarStale,
  kReasonBaseStale,
  kReasonRecovered,
  kReasonCorridorEnds,
  kReasonNoRoomToTurn,
  kReasonWaitingForPerson,
  kReasonWaitingNoRoom,
  // Numbers and lists as the language says them: the mark between a number's whole part and
  // its fraction, a speed, the last two of a list.
  kDecimalMark,
  kSpeedWords,
  kListAnd,
  // The parts the self-test names aloud that are not devices, and its opening words.
  kDeviceController,
  kCheckSound,
  kCheckVision,
  kCheckGuide,
  kCheckView,
  kCheckLink,
  kSelftestIntro,
  // The speech's loudness, stepped by the user (a gesture).
  kLouder,
  kQuieter,
  kLoudest,
  kQuietest,
};

const char* Name(MessageId id);
std::optional<MessageId> FindMessage(const std::string& name);
std::vector<MessageId> AllMessages();
// The placeholders the English text of a message holds ("reason", ...): the ones a translation
// may use.
std::vector<std::string> Placeholders(const std::string& text);

class MessageCatalogue {
 public:
  static MessageCatalogue English();
  // Replaces texts from a TOML file; returns the errors ("FILE:LINE: ..."), empty when all is well.
  // A message file is a page of sentences; anything larger than this is not one.
  static constexpr std::uintmax_t kMaxMessageFileBytes = 256 * 1024;
  // `set`, when given, receives the messages the file sets (what it leaves out is the rest).
  std::vector<std::string> LoadOverrides(const std::string& path,
                                         std::vector<MessageId>* set = nullptr);
  std::vector<std::string> ParseOverrides(const std::string& toml_text, const std::string& source,
                                          std::vector<MessageId>* set = nullptr);

  const std::string& Text(MessageId id) const { return texts_.at(id); }
  // The text with its placeholders filled; unknown placeholders are left as they are.
  std::string Format(MessageId id, const std::map<std::string, std::string>& values = {}) const;
  // A number as the language writes it for speech (espeak-ng reads it in the voice's language):
  // `decimals` places, the fraction's last zeros dropped ("0.4", "0,35", "1").
  std::string Number(double value, int decimals) const;
  // "a, b and c" (kListAnd joins the last two).
  std::string List(const std::vector<std::string>& items) const;

 private:
  std::map<MessageId, std::string> texts_;
};

}  // namespace idog::access
