# Spotify's Basic Pitch model (Apache-2.0), fetched at configure time from the npm registry and
# unpacked into <build>/models/basic-pitch; never committed. Pinned to one release and checked by
# the tarball's SHA-256. Sets GTR_BASIC_PITCH_DIR (empty when the fetch is switched off).
option(GTR_FETCH_BASIC_PITCH "Fetch the Basic Pitch model for audio references (compare)" ON)
set(GTR_BASIC_PITCH_VERSION 1.0.1)
set(GTR_BASIC_PITCH_SHA256 8efee25e266e4a06bb2a8f3a86ad934179a2db2845c1544a9b2e43b37a74a874)
set(GTR_BASIC_PITCH_URL
    "https://registry.npmjs.org/@spotify/basic-pitch/-/basic-pitch-${GTR_BASIC_PITCH_VERSION}.tgz"
    CACHE STRING "Where the Basic Pitch npm tarball is fetched from (a mirror, or file:///path)")
set(GTR_BASIC_PITCH_DIR "")
if(GTR_FETCH_BASIC_PITCH)
  set(_bp_root ${CMAKE_BINARY_DIR}/models)
  set(_bp_dir ${_bp_root}/basic-pitch)
  set(_bp_stamp ${_bp_dir}/.sha256)
  set(_bp_have "")
  if(EXISTS ${_bp_stamp})
    file(READ ${_bp_stamp} _bp_have)
    string(STRIP "${_bp_have}" _bp_have)
  endif()
  if(NOT _bp_have STREQUAL GTR_BASIC_PITCH_SHA256 OR NOT EXISTS ${_bp_dir}/model.json
     OR NOT EXISTS ${_bp_dir}/group1-shard1of1.bin)
    set(_bp_tgz ${_bp_root}/basic-pitch-${GTR_BASIC_PITCH_VERSION}.tgz)
    message(STATUS "Fetching the Basic Pitch model ${GTR_BASIC_PITCH_VERSION} from ${GTR_BASIC_PITCH_URL}")
    file(DOWNLOAD ${GTR_BASIC_PITCH_URL} ${_bp_tgz} STATUS _bp_status TLS_VERIFY ON)
    list(GET _bp_status 0 _bp_code)
    if(NOT _bp_code EQUAL 0)
      list(GET _bp_status 1 _bp_message)
      file(REMOVE ${_bp_tgz})
      message(FATAL_ERROR "Could not fetch the Basic Pitch model from ${GTR_BASIC_PITCH_URL}: ${_bp_message}\n"
                          "It is needed to compare against audio references. Point GTR_BASIC_PITCH_URL at a copy "
                          "(file:///path/basic-pitch-${GTR_BASIC_PITCH_VERSION}.tgz) or configure with "
                          "-DGTR_FETCH_BASIC_PITCH=OFF to build without it.")
    endif()
    file(SHA256 ${_bp_tgz} _bp_sum)
    if(NOT _bp_sum STREQUAL GTR_BASIC_PITCH_SHA256)
      file(REMOVE ${_bp_tgz})
      message(FATAL_ERROR "The Basic Pitch tarball from ${GTR_BASIC_PITCH_URL} has SHA-256 ${_bp_sum}, "
                          "expected ${GTR_BASIC_PITCH_SHA256}: refusing it.")
    endif()
    set(_bp_tmp ${_bp_root}/unpack)
    file(REMOVE_RECURSE ${_bp_tmp} ${_bp_dir})
    file(ARCHIVE_EXTRACT INPUT ${_bp_tgz} DESTINATION ${_bp_tmp} PATTERNS package/model/* package/LICENSE)
    file(MAKE_DIRECTORY ${_bp_dir})
    file(COPY ${_bp_tmp}/package/model/model.json ${_bp_tmp}/package/model/group1-shard1of1.bin
              ${_bp_tmp}/package/LICENSE DESTINATION ${_bp_dir})
    file(REMOVE_RECURSE ${_bp_tmp})
    file(REMOVE ${_bp_tgz})
    file(WRITE ${_bp_stamp} "${GTR_BASIC_PITCH_SHA256}\n")
  endif()
  set(GTR_BASIC_PITCH_DIR ${_bp_dir})
endif()
