# Warning flags and sanitizer handling shared by every target (through pa10_options).
add_library(pa10_options INTERFACE)
add_library(pa10::options ALIAS pa10_options)
target_compile_options(pa10_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Woverloaded-virtual -Wdouble-promotion -Wformat=2)
if(PA10_WERROR)
  target_compile_options(pa10_options INTERFACE -Werror)
  # GCC 12 misfires -Wrestrict inside libstdc++'s std::string operator+ at -O2/-O3 (GCC bug
  # 105329, fixed in GCC 13): Release failed on parameters.cpp, tracker_protocol.cpp, csv.cpp
  # and errors.hpp. The warning stays visible; it only does not stop the build.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(pa10_options INTERFACE -Wno-error=restrict)
  endif()
endif()

if(PA10_SANITIZE)
  set(_san ${PA10_SANITIZE})
  list(SORT _san)
  list(REMOVE_DUPLICATES _san)
  foreach(s IN LISTS _san)
    if(NOT s MATCHES "^(address|undefined|thread)$")
      message(FATAL_ERROR "PA10_SANITIZE: unknown sanitizer '${s}' (allowed: address, undefined, thread)")
    endif()
  endforeach()
  if("thread" IN_LIST _san AND "address" IN_LIST _san)
    message(FATAL_ERROR "PA10_SANITIZE: 'thread' cannot be combined with 'address' (the runtimes conflict)")
  endif()
  list(JOIN _san "," _san_flag)
  # For every target, the tests and the allocation hook included: translation units built with
  # and without ASan disagree on Eigen's aligned allocation (Eigen turns its "malloc is already
  # aligned" shortcut off under __SANITIZE_ADDRESS__), and memory allocated in one is freed
  # wrongly in the other.
  add_compile_options(-fsanitize=${_san_flag} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_san_flag})
  message(STATUS "pa10cal: sanitizers ${_san_flag}")
endif()

# Flags for the hot path (compensator, benchmarks of it). KDL peers never get these.
add_library(pa10_hot INTERFACE)
add_library(pa10::hot ALIAS pa10_hot)
if(PA10_NATIVE)
  target_compile_options(pa10_hot INTERFACE -march=native)
endif()
