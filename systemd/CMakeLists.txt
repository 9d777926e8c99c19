# The service: the unit with the install paths filled in, its user, the
# udev rules that give that user the camera and GPIO devices, and the
# receive buffers GigE Vision streams need.
configure_file(binlightd.service.in binlightd.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/binlightd.service DESTINATION lib/systemd/system)
install(FILES binlight.sysusers.conf DESTINATION lib/sysusers.d RENAME binlight.conf)
install(FILES 70-binlight.rules DESTINATION lib/udev/rules.d)
install(FILES 60-binlight-gige.conf DESTINATION lib/sysctl.d)
