function session_set_device_message(s, device, message)
%SESSION_SET_DEVICE_MESSAGE The driver's message for a failed device
%   (constants().TELEOP_FAULT_*), named by the outcome.
otforce_mex('session_set_device_message', s, device, message);
end
