# Robot back-ends. Each lives in its own folder as an OBJECT library (so its static
# BackendRegistrar is linked in) and is added to panservo_plugins with one line here.
add_library(panservo_plugins INTERFACE)
