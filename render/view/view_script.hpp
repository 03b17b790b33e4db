// `lfedit view --script FILE`: the actions that drive the window, for tests and recordings. One
// action a line; blank lines and lines starting with '#' are skipped:
//   frames N         let N frames pass (N >= 1)
//   screenshot PATH  the rendered image alone, at --size, written as `lfedit render -o PATH`
//                    writes it (relative paths against the working folder)
//   set NAME VALUE   a param, as a slider would set it (checked against its range)
//   window-screenshot PATH  the whole window as shown, controls and all (for documentation)
//   wait-reload      wait until the scene file changes and has been reloaded, with or without
//                    errors
//   key KEY          a key press: F12 (screenshot and scene, as the window's F12), Escape (quit)
//   quit             close the window; the end of the script quits too
#pragma once

#include <string>
#include <vector>

namespace lf::view {

struct ScriptAction {
  enum class Kind { Frames, Screenshot, WindowScreenshot, Set, WaitReload, Key, Quit };
  Kind kind = Kind::Quit;
  int frames = 0;  // Frames
  std::string
      text;  // Screenshot, WindowScreenshot: the path; Set: the param's name; Key: the key's name
  double value = 0.0;  // Set
  int line = 0;        // 1-based, in the script
};

// The keys `key` knows.
const std::vector<std::string>& script_keys();

// lf::Error "FILE:LINE: ..." for an unknown action, a missing, extra or malformed argument, or
// an unknown key.
std::vector<ScriptAction> parse_view_script(const std::string& text, const std::string& file);

}  // namespace lf::view
