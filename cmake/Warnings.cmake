# Strict warnings and the numerics highway-env parity needs, for our own targets only.
function(sratrl_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wno-sign-conversion -Werror)
  # No FMA contraction: highway-env's NumPy arithmetic rounds every product separately.
  target_compile_options(${target} PRIVATE -ffp-contract=off)
  # errno from libm is never read; without it sqrt and friends inline (values are unchanged).
  target_compile_options(${target} PRIVATE -fno-math-errno)
endfunction()
