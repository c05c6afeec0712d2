<?xml version="1.0"?>
<package format="3">
  <name>usvs</name>
  <version>0.1.0</version>
  <description>Ultrasound visual servoing on B-mode image moments (Mebarki, Krupa, Collewet, MICCAI 2008): simulator, polar Fourier active contour, moment features and their interaction matrix, closed loop on ViSP.</description>
  <maintainer email="usvs@example.org">usvs developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>libvisp-dev</depend>
  <depend>libopencv-dev</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>nlohmann-json-dev</depend>
  <build_depend>libcli11-dev</build_depend>
  <test_depend>gtest</test_depend>
  <export>
    <build_type>cmake</build_type>
  </export>
</package>
