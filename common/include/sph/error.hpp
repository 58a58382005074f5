#pragma once
// The project's one exception type. Library code throws it (or a subclass) with a message that
// names what failed and how to fix it; only app/ catches it and maps it to an exit code.
#include <stdexcept>
#include <string>

namespace sph {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Bad user input: a case file, a --set override, a command-line argument, an input image.
class InputError : public Error {
public:
    using Error::Error;
};

/// The simulation went unstable; the message carries step, time, particle and quantity.
class InstabilityError : public Error {
public:
    using Error::Error;
};

/// A file could not be read or written.
class IoError : public Error {
public:
    using Error::Error;
};

} // namespace sph
