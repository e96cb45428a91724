#include "input/bindings.h"

namespace app::input {

std::string BindingsText() {
  std::string s = "| action | keyboard / mouse | gamepad |\n|---|---|---|\n";
  for (const Binding& b : kBindings)
    s += std::string("| ") + b.what + " | " + b.keys + " | " + (*b.gamepad ? b.gamepad : "") + " |\n";
  return s;
}

}  // namespace app::input
