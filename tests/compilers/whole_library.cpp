// The whole library in header-only mode, through its entry header: .ci/run's GCC stage runs GCC's
// front end over it (-fsyntax-only -Wall -Wextra -Werror), so every inline function of the
// analyses and the templates they instantiate pass GCC as well as Clang, the README's compiler.
#include "tricept/tricept.hpp"
