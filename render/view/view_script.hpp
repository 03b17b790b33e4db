// `lfedit view --script FILE`: the actions that drive the window, for tests and recordings. One
// action a line; blank lines and lines starting with '#' are skipped:
//   frames N         let N frames pass (N >= 1)
//   screenshot PATH  the rendered image alone, at --size, written as `lfedit render -o PATH`
//                    writes it (relative paths against the working folder)
//   set NAME VALUE   a param, as a slider would set it (checked against its range)
//   window-screenshot PATH  the whole window as shown, controls and all (for documentation)
//   wait-reload      wait until the scene file changes and has been reloaded, with or without
//                    errors
//   key KEY          a key press: F12 (screenshot and scene, as the window's F12), Escape (quit),
//                    Left, Right, Up, Down (the eye a step over the camera plane), Home (the
//                    camera back where the scene puts it)
//   drag orbit|pan DX DY  a mouse drag over the image by DX, DY pixels (x right, y down): orbit
//                    about the point the view looks at, or pan
//   scroll N         the mouse wheel N notches over the image (positive: toward the point looked
//   at) click X Y        a click on the image's pixel (X, Y): focus on what it shows (autofocus)
//   hold             the mouse held down: frames draw as while the user drags (a few lens
//                    samples, progressive refinement) until `release`
//   release          the mouse let go: the next frame draws every lens sample
//   edit PATH        the text pane's content replaced by PATH's text and applied (the file
//                    itself is not written)
//   quit             close the window; the end of the script quits too
#pragma once

#include <string>
#include <vector>

namespace lf::view {

struct ScriptAction {
  enum class Kind {
    Frames,
    Screenshot,
    WindowScreenshot,
    Set,
    WaitReload,
    Key,
    Drag,
    Scroll,
    Click,
    Hold,
    Release,
    Edit,
    Quit
  };
  Kind kind = Kind::Quit;
  int frames = 0;       // Frames
  double x = 0, y = 0;  // Drag: the motion; Scroll: notches in x; Click: the pixel
  bool pan = false;     // Drag: pan rather than orbit
  // Screenshot, WindowScreenshot, Edit: the path; Set: the param's name; Key: the key's name.
  std::string text;
  double value = 0.0;  // Set
  int line = 0;        // 1-based, in the script
};

// The keys `key` knows.
const std::vector<std::string>& script_keys();

// lf::Error "FILE:LINE: ..." for an unknown action, a missing, extra or malformed argument, or
// an unknown key.
std::vector<ScriptAction> parse_view_script(const std::string& text, const std::string& file);

}  // namespace lf::view
