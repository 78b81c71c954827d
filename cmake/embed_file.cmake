# Writes a C++ header that holds the bytes of INPUT as a string literal named NAME; the header is
# rewritten only when its text changes (so that what includes it is not recompiled for nothing).
# Usage: include() it with INPUT, OUTPUT and NAME set (at configure time: src/CMakeLists.txt), or
# cmake -DINPUT=... -DOUTPUT=... -DNAME=... -P embed_file.cmake
file(READ "${INPUT}" content HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "\\\\x\\1" escaped "${content}")
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${INPUT} by cmake/embed_file.cmake. Do not edit.\n"
  "#pragma once\n#include <string_view>\n"
  "inline constexpr std::string_view ${NAME}{\"${escaped}\", sizeof(\"${escaped}\") - 1};\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
