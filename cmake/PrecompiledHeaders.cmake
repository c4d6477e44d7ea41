# Precompiled headers: the third-party and standard headers most translation units include are
# parsed once per target instead of once per file (CI builds everything twice, Release and
# sanitizers, from nothing). Sources compiled with other flags than their target (kernel.cc's
# -ffast-math) skip them: GCC would refuse the precompiled header.
option(UAVSEC_PRECOMPILE_HEADERS "Precompile the common third-party and standard headers" ON)

set(UAVSEC_PCH_COMMON <Eigen/Core> <algorithm> <cmath> <cstdint> <filesystem> <fstream> <map>
    <sstream> <string> <vector>)

# uavsec_precompile_headers(TARGET [HEADER...]): TARGET precompiles the common set and HEADERs.
function(uavsec_precompile_headers target)
  if(UAVSEC_PRECOMPILE_HEADERS)
    target_precompile_headers(${target} PRIVATE ${UAVSEC_PCH_COMMON} ${ARGN})
  endif()
endfunction()
