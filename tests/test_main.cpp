// doctest's runner and main(), compiled once for every suite (it costs seconds per translation
// unit, more under the sanitizers).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>
