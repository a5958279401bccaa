// What a blind user hears when iDog will not start: under a service (Restart=on-failure) the
// log is read by nobody beside them. The "refused" earcon and the message, through the sound
// output the config names (its [audio] sink, then its fallback) as far as the file can be read,
// or the default device, then idog-speech.wav in the state folder (app/paths.hpp).
#pragma once

#include <string>

#include "accessibility/messages.hpp"

namespace idog::app {

// Says `id` (from the config's message file, when it names one that loads) before an exit.
// Returns a line for the log: where it was said, or why it could not be.
std::string SayBeforeExit(const std::string& config_path, access::MessageId id);
// The refusal of a config that is not there or has errors: "... is missing" or "... has errors".
std::string SayConfigRefused(const std::string& config_path);

}  // namespace idog::app
