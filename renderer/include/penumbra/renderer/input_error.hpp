// The one error type for bad user input: the message names the file and the element
// ("scene.gltf: mesh 3, primitive 0: index 812 out of range"). Caught at the tool's top
// level, which prints it and exits non-zero.
#pragma once
#include <stdexcept>
#include <string>

namespace penumbra {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace penumbra
