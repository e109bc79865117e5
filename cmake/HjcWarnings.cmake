# hjc_set_warnings(<target>): the warning set every hjc target compiles with.
function(hjc_set_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
    -Wcast-align -Wformat=2 -Wimplicit-fallthrough)
endfunction()

# hjc_set_numeric_flags(<target>): flags for the numerical kernels. No
# -ffast-math: tubes are +-inf and NaN checks must keep working; but sqrt need
# not set errno, which is what keeps GCC from vectorizing the stencil loops.
function(hjc_set_numeric_flags target)
  target_compile_options(${target} PRIVATE -fno-math-errno)
  if(HJC_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()
