# relief_warnings: an INTERFACE target carrying the project's warning flags, and
# relief_sanitize: the sanitizer flags chosen by RELIEF_SANITIZE (empty when unset).
add_library(relief_warnings INTERFACE)
target_compile_options(relief_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wpedantic
                                 -Wno-missing-field-initializers>)

add_library(relief_sanitize INTERFACE)
if(RELIEF_SANITIZE)
  target_compile_options(relief_sanitize INTERFACE -fsanitize=${RELIEF_SANITIZE}
                         -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(relief_sanitize INTERFACE -fsanitize=${RELIEF_SANITIZE})
endif()
if(RELIEF_FUZZ)
  # Coverage for libFuzzer's guidance in every library; only the fuzz targets link its main.
  target_compile_options(relief_sanitize INTERFACE -fsanitize=fuzzer-no-link)
endif()
