# auv-mrafc on the official ROS 2 Jazzy image: colcon-built packages, nodes started with `ros2 run`.
# Build from the repository root:  docker build -f docker/Dockerfile -t auv-mrafc .
FROM ros:jazzy-ros-base

SHELL ["/bin/bash", "-o", "pipefail", "-c"]

# Python dependencies: numeric stack from Ubuntu 24.04 (noble) packages; cvxpy, Clarabel, rosbags
# and mcap are not packaged there, so they come from PyPI with the versions pinned in requirements.txt.
# hadolint DL3008 (pin apt versions) is ignored in .hadolint.yaml: the ROS apt repository keeps only
# the newest build of each package, so pinned versions break the build within weeks.
RUN apt-get update \
    && apt-get install -y --no-install-recommends \
        python3-pip python3-numpy python3-scipy python3-matplotlib python3-yaml \
        python3-colcon-common-extensions \
        ros-jazzy-nav-msgs ros-jazzy-geometry-msgs ros-jazzy-sensor-msgs \
        ros-jazzy-diagnostic-msgs ros-jazzy-rosgraph-msgs ros-jazzy-std-srvs ros-jazzy-lifecycle-msgs \
    && rm -rf /var/lib/apt/lists/*

RUN pip3 install --no-cache-dir --break-system-packages \
        cvxpy==1.9.3 clarabel==0.11.1 rosbags==0.11.9 mcap==1.6.0

WORKDIR /ws
COPY auv_msgs_py src/auv_msgs_py
COPY auv_sim src/auv_sim
COPY auv_guidance src/auv_guidance
COPY auv_control src/auv_control
COPY auv_eval src/auv_eval
COPY scripts /ws/scripts

RUN source /opt/ros/jazzy/setup.bash \
    && colcon build --base-paths src --event-handlers console_direct- \
    && rm -rf build log

COPY docker/entrypoint.sh /entrypoint.sh
ENV ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
    AUV_MRAFC_OUT=/ws/out
ENTRYPOINT ["/entrypoint.sh"]
CMD ["/ws/scripts/launch_suite.sh", "--scenario", "paper_ideal", "--controller", "mrafc", "--out", "/ws/out/paper_ideal"]
