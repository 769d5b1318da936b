#pragma once
// The one exception type the stage libraries throw for bad input (a missing or corrupt file,
// an image of the wrong type or size, a device that cannot be opened). Its message always names
// the offending file, topic or device and says what is wrong, so callers can print it as is.
#include <stdexcept>
#include <string>

namespace kinect3d {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace kinect3d
