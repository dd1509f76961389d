# The Debian package (`cpack -G DEB` in a build folder, or `cmake --build
# build --target package`): one package `adhuc` with the library, its headers,
# CMake and pkg-config files, the `adhuc` program and the shipped activity
# model (the kernels and the rejector models are embedded in the library).
# Installed under /usr. Its dependencies are those of the binaries, found by
# dpkg-shlibdeps (dpkg-dev), plus an OpenCL device driver (PoCL's CPU device,
# or any other ICD) recommended: without one the CPU reference runs.
# Tested by tests/package/check_deb.cmake (the ctest `debian_package`).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME adhuc)
set(CPACK_PACKAGE_VENDOR "AdHuC engine")
set(CPACK_PACKAGE_CONTACT "AdHuC maintainers <maintainers@users.noreply.adhucengine.example>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "activity recognition of multiple individuals from RGB-D sequences (AdHuC)")
set(CPACK_PACKAGE_DESCRIPTION
    "Localizes people in 3D, tracks them, describes each person's space-time features \
with adaptive HOG3D and says what each person does with a bag-of-words \
chi-squared SVM; OpenCL kernels with a bit-identical CPU reference. Library, \
headers, CMake and pkg-config files, the adhuc program and the shipped model.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # adhuc_VERSION_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "pocl-opencl-icd | opencl-icd")
# The CMake package and the headers are for building against the library:
# a compiler is suggested, not required.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "g++, cmake, pkg-config")
set(CPACK_STRIP_FILES ON)
include(CPack)
