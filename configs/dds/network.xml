<?xml version="1.0" encoding="UTF-8"?>
<!-- Eclipse Cyclone DDS (0.10) for dds_bridge across two PCs: the interface and the other PC come
     from the environment, so one file serves both sides and nothing here names a network:
       HOLO_DDS_INTERFACE=eth0 HOLO_DDS_PEER=render-pc holo launch launch/dds_capture.yaml \
           dds_config:=configs/dds/network.xml
     (and on the render PC the same with HOLO_DDS_PEER=capture-pc and launch/dds_render.yaml).
     An unset variable is an error naming it. Otherwise as loopback.xml: no multicast, unicast
     discovery of the peer, 62000-byte fragments (IP splits each to the interface's MTU; lower
     FragmentSize to 1344B on a network that drops IP fragments), a 4 MiB socket receive buffer.
     Domain id="any": the bridge's domain_id parameter picks the domain. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${HOLO_DDS_INTERFACE:?names the network interface, e.g. eth0}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <!-- Large datagrams cut a 1.6 MB RGBD frame into ~27 fragments instead of ~1200 at the
           1344-byte default; the IP layer fragments what exceeds the MTU. -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
    </General>
    <Discovery>
      <!-- Without multicast every participant needs a well-known port: participant indices
           0..MaxAutoParticipantIndex, probed on the peer. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${HOLO_DDS_PEER:?names the other PC (address or host name)}"/>
      </Peers>
    </Discovery>
    <Internal>
      <!-- Room for several frames in flight (net.core.rmem_max caps it; 4 MiB on Debian 12's default here). -->
      <SocketReceiveBufferSize min="default" max="4MiB"/>
      <Watermarks>
        <WhcHigh>8MiB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
