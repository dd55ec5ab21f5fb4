# Stand-ins for hardware: digital twin, controller and tracker emulators, UML/vcan scripts.
