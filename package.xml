<?xml version="1.0"?>
<package format="3">
  <name>usvs</name>
  <version>0.1.0</version>
  <description>Ultrasound visual servoing on B-mode image moments (Mebarki, Krupa, Collewet, MICCAI 2008): simulator, polar Fourier active contour, moment features and their interaction matrix, closed loop on ViSP.</description>
  <!-- The maintainers' role, with the no-reply address the repository's commits are made under
       (the repository has no public host, so no url: issues go to the project's own tracker). -->
  <maintainer email="maintainers@users.noreply.usvs.example">usvs maintainers</maintainer>
  <license>GPL-2.0-or-later</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>libvisp-dev</depend>
  <depend>libopencv-dev</depend>
  <depend>eigen</depend>
  <depend>nlohmann-json-dev</depend>
  <depend>libgdcm-dev</depend>
  <build_depend>yaml-cpp</build_depend>
  <build_depend>libspng-dev</build_depend>
  <build_depend>libturbojpeg0-dev</build_depend>
  <build_depend>zlib</build_depend>
  <build_depend>libcli11-dev</build_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>gtest</test_depend>
  <export>
    <build_type>cmake</build_type>
  </export>
</package>
