# cmake -DIN=file -DOUT=file.cpp -DNAME=symbol -P embed.cmake: the file's text as a C++ string constant
# indoormap::outputs::<NAME> (a raw string literal; the file must not contain the delimiter).
file(READ "${IN}" content)
string(FIND "${content}" ")indoormap_embed\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter")
endif()
file(WRITE "${OUT}.tmp" "// Generated from ${IN} by cmake/embed.cmake; do not edit.\n#include <string_view>\nnamespace indoormap::outputs {\nextern const std::string_view ${NAME};\nconst std::string_view ${NAME} = R\"indoormap_embed(${content})indoormap_embed\";\n}\n")
file(RENAME "${OUT}.tmp" "${OUT}")
