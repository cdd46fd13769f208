# Sanitizer and fuzzing builds (issue 17 points 7-8). Each goes in a build folder of its own:
#
#   tools/sanitize.sh            cmake -DEXS2D_SANITIZE=address,undefined (or thread) -> unit/integration tests
#   tools/fuzz.sh                cmake -DEXS2D_FUZZ=ON with clang -> libFuzzer targets under <build>/bin
#
# Both instrument every project and generated file (not the Debian libraries) and make every UBSan finding
# fatal, so a test or a fuzz run fails on it. Warnings are not errors there: the checked build (gcc, -Werror)
# is the one that judges warnings.
option(EXS2D_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
set(EXS2D_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined | thread | empty")

if(EXS2D_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EXS2D_FUZZ needs clang: -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

if(EXS2D_SANITIZE)
  if(EXS2D_FUZZ)
    message(FATAL_ERROR "EXS2D_FUZZ already instruments with address,undefined: leave EXS2D_SANITIZE empty")
  endif()
  add_compile_options(-fsanitize=${EXS2D_SANITIZE} -fno-omit-frame-pointer -g)
  if(EXS2D_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  add_link_options(-fsanitize=${EXS2D_SANITIZE})
endif()

if(EXS2D_FUZZ OR EXS2D_SANITIZE)
  set(EXS2D_WARNING_FLAGS -Wall -Wno-deprecated-declarations)
endif()
