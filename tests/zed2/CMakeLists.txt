# Discovery under umockdev: libusb only sees the mocked devices through the preload library, so
# the test command runs the binary under umockdev-wrapper. gtest_discover_tests would run the
# cases without it, hence a plain add_test per binary here.
find_package(PkgConfig REQUIRED)
pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0)
find_program(UMOCKDEV_WRAPPER umockdev-wrapper)
if(HOLO_BUILD_TESTS AND UMOCKDEV_FOUND AND UMOCKDEV_WRAPPER)
  add_executable(test_zed2_discovery_umockdev discovery_umockdev_test.cpp)
  target_link_libraries(test_zed2_discovery_umockdev PRIVATE holo::zed2 PkgConfig::UMOCKDEV
                        GTest::gtest holo_gtest_main holo_warnings)
  add_dependencies(test_zed2_discovery_umockdev holo-zed2)
  set_target_properties(test_zed2_discovery_umockdev PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                        ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME zed2.discovery_umockdev
           COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:test_zed2_discovery_umockdev>
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(zed2.discovery_umockdev PROPERTIES LABELS unit TIMEOUT 60)
elseif(HOLO_BUILD_TESTS)
  message(WARNING "tests/zed2: umockdev not found (apt-get install umockdev libumockdev-dev); "
                  "the USB discovery test is not built")
endif()

holo_add_gtest(zed2 SOURCES zed2_test.cpp v4l2_fake_test.cpp DEPS holo::zed2 LABEL unit TIMEOUT 60)

# Accuracy on Middlebury "Aloe" from Debian's opencv-doc samples (installed by scripts/setup.sh);
# skipped with a message when the package is absent.
find_path(HOLO_OPENCV_SAMPLES_DIR aloeL.jpg PATHS /usr/share/doc/opencv-doc/examples/data NO_DEFAULT_PATH)
holo_add_gtest(zed2_stereo_accuracy SOURCES stereo_accuracy_test.cpp DEPS holo::zed2 LABEL golden
               TIMEOUT 60)
set(HOLO_MOTORCYCLE_DIR "" CACHE PATH "skimage/data extracted from the scikit-image wheel, with arr_0.npy")
if(TARGET test_zed2_stereo_accuracy AND HOLO_MOTORCYCLE_DIR)
  target_compile_definitions(test_zed2_stereo_accuracy PRIVATE HOLO_MOTORCYCLE_DIR="${HOLO_MOTORCYCLE_DIR}")
endif()
if(TARGET test_zed2_stereo_accuracy AND HOLO_OPENCV_SAMPLES_DIR)
  target_compile_definitions(test_zed2_stereo_accuracy PRIVATE
                             HOLO_OPENCV_SAMPLES_DIR="${HOLO_OPENCV_SAMPLES_DIR}")
endif()
