#include "view_script.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "args.hpp"
#include "lf/error.hpp"

namespace lf::view {

const std::vector<std::string>& script_keys() {
  static const std::vector<std::string> keys = {"F12", "Escape", "Left", "Right",
                                                "Up",  "Down",   "Home"};
  return keys;
}

std::vector<ScriptAction> parse_view_script(const std::string& text, const std::string& file) {
  std::vector<ScriptAction> actions;
  std::istringstream in(text);
  std::string raw;
  int number = 0;
  while (std::getline(in, raw)) {
    ++number;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    std::istringstream words(raw);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (w.empty() || w[0][0] == '#') continue;
    const std::string where = file + ":" + std::to_string(number) + ": ";
    auto want = [&](size_t n, const char* form) {
      static const char* const counts[] = {"no argument", "one argument", "two arguments",
                                           "three arguments"};
      if (w.size() != n + 1) throw Error(where + w[0] + " takes " + counts[n] + ": " + form);
    };
    auto number_at = [&](const std::string& word, const std::string& what) {
      try {
        return parse_number(word, what);
      } catch (const Error& e) {
        throw Error(where + e.what());
      }
    };
    ScriptAction a;
    a.line = number;
    const std::string& verb = w[0];
    if (verb == "frames") {
      want(1, "frames N");
      try {
        a.frames = parse_positive_int(w[1], "frames");
      } catch (const Error& e) {
        throw Error(where + e.what());
      }
      a.kind = ScriptAction::Kind::Frames;
    } else if (verb == "screenshot") {
      want(1, "screenshot PATH");
      a.kind = ScriptAction::Kind::Screenshot;
      a.text = w[1];
    } else if (verb == "window-screenshot") {
      want(1, "window-screenshot PATH");
      a.kind = ScriptAction::Kind::WindowScreenshot;
      a.text = w[1];
    } else if (verb == "set") {
      want(2, "set NAME VALUE");
      a.kind = ScriptAction::Kind::Set;
      a.text = w[1];
      try {
        a.value = parse_number(w[2], "set " + w[1]);
      } catch (const Error& e) {
        throw Error(where + e.what());
      }
    } else if (verb == "wait-reload") {
      want(0, "wait-reload");
      a.kind = ScriptAction::Kind::WaitReload;
    } else if (verb == "key") {
      want(1, "key KEY");
      const auto& keys = script_keys();
      if (std::find(keys.begin(), keys.end(), w[1]) == keys.end()) {
        std::string list;
        for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
        throw Error(where + "unknown key '" + w[1] + "' (keys: " + list + ")");
      }
      a.kind = ScriptAction::Kind::Key;
      a.text = w[1];
    } else if (verb == "drag") {
      want(3, "drag orbit|pan DX DY");
      if (w[1] != "orbit" && w[1] != "pan")
        throw Error(where + "drag takes orbit or pan, found '" + w[1] + "'");
      a.kind = ScriptAction::Kind::Drag;
      a.pan = w[1] == "pan";
      a.x = number_at(w[2], "drag DX");
      a.y = number_at(w[3], "drag DY");
    } else if (verb == "scroll") {
      want(1, "scroll N");
      a.kind = ScriptAction::Kind::Scroll;
      a.x = number_at(w[1], "scroll N");
    } else if (verb == "click") {
      want(2, "click X Y");
      a.kind = ScriptAction::Kind::Click;
      a.x = number_at(w[1], "click X");
      a.y = number_at(w[2], "click Y");
    } else if (verb == "hold") {
      want(0, "hold");
      a.kind = ScriptAction::Kind::Hold;
    } else if (verb == "release") {
      want(0, "release");
      a.kind = ScriptAction::Kind::Release;
    } else if (verb == "edit") {
      want(1, "edit PATH");
      a.kind = ScriptAction::Kind::Edit;
      a.text = w[1];
    } else if (verb == "quit") {
      want(0, "quit");
      a.kind = ScriptAction::Kind::Quit;
    } else {
      throw Error(where + "unknown action '" + verb +
                  "' (actions: frames N, screenshot PATH, window-screenshot PATH, set NAME VALUE, "
                  "wait-reload, key KEY, drag orbit|pan DX DY, scroll N, click X Y, hold, release, "
                  "edit PATH, quit)");
    }
    actions.push_back(std::move(a));
  }
  return actions;
}

}  // namespace lf::view
