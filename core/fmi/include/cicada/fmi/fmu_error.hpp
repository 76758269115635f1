#pragma once
// The one exception the FMU library throws: bad input (the archive, its model description, its
// binary, an instance the FMU refuses to create). Its text names the FMU file and what is wrong,
// ready for the user; a host reports it and exits 2.
#include <stdexcept>

namespace cicada::fmi {

class FmuError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cicada::fmi
