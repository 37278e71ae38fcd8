"""
The operator's view: what the node decides, as a Foxglove WebSocket server, without ROS.

A crane operator opens the Foxglove app on the ship's network, connects to the node's
address and sees the alert, the margins and the crane; the screen needs no ROS
installation. Layers, functional core first:

- :mod:`fc_monitor.view.channels`: the channels, their topics and schemas (pure data);
- :mod:`fc_monitor.view.records`: one output or input of the node to the record a
  channel carries (pure functions of the message);
- :mod:`fc_monitor.view.scene`: barge, boom, wire and load at a configuration, with the
  predicted motion envelope of hook and load (pure geometry);
- :mod:`fc_monitor.view.state`: what is sent when: conflation of the joint states, the
  latest record of every channel for a client that joins (pure, time passed in);
- :mod:`fc_monitor.view.sdk`: the Foxglove SDK (the optional extra ``view``): its
  messages and the server;
- :mod:`fc_monitor.view.process`: the view process, which serves the live view beside
  the node (:class:`~fc_monitor.view.state.ViewState` and the SDK's server), fed
  through a socket (:mod:`fc_monitor.view.pipe`: what crosses);
- :mod:`fc_monitor.view.server`: the node's side, :class:`~fc_monitor.view.server.LiveView`
  (slots, a bounded queue, the hand-off that never waits, the view process's status);
- :mod:`fc_monitor.view.playback`: the playback of a decision log (``fc-monitor view
  LOG``).

Only :mod:`~fc_monitor.view.sdk` and :mod:`~fc_monitor.view.playback` import
``foxglove``, and the node imports neither: only ``server`` (when its ``view_port``
parameter is set) and what that needs.
"""
