# hadolint configuration for docker/Dockerfile.
ignored:
  # Pinning apt package versions: the ROS and Ubuntu repositories drop superseded builds, so exact
  # pins stop the image from building; the base image tag and the PyPI pins fix what matters.
  - DL3008
