# tests/oracle/install_oracles.cmake: the ctest fixture npm_oracles_install. Installs the npm
# packages pinned in package-lock.json (the MikkTSpace reference, gltf-validator) into
# ORACLE_DIR, a folder of the build tree that CMake filled with package.json,
# package-lock.json and the oracle scripts. Fails with a message saying what is missing.
#   cmake -DORACLE_DIR=<build>/oracle -DNPM=<npm> -P install_oracles.cmake
if(NOT NPM OR NOT EXISTS "${NPM}")
  message(FATAL_ERROR "npm was not found when CMake configured the build: the oracle tests "
          "need Node.js and npm (scripts/install-deps.sh installs them); re-run cmake after "
          "installing them")
endif()
execute_process(COMMAND "${NPM}" ci --no-audit --no-fund --loglevel=error
                WORKING_DIRECTORY "${ORACLE_DIR}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "'npm ci' in ${ORACLE_DIR} failed (${rc}): the oracle packages "
          "(mikktspace, gltf-validator) could not be installed; the npm registry must be "
          "reachable, or its packages in npm's cache")
endif()
