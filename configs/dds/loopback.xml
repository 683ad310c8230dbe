<?xml version="1.0" encoding="UTF-8"?>
<!-- Eclipse Cyclone DDS (0.10) for dds_bridge on one machine: the loopback interface only, no
     multicast, unicast discovery of peers on 127.0.0.1. The tests and the default launch files use
     it; an exhibit split over two PCs names its real interface and the other PC as a peer instead.
     Domain id="any": the bridge's domain_id parameter picks the domain. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <!-- Loopback's MTU is 64 KiB: large datagrams cut a 1.6 MB RGBD frame into ~27 fragments
           instead of ~1200 at the 1344-byte default. -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
    </General>
    <Discovery>
      <!-- Without multicast every participant needs a well-known port: participant indices
           0..MaxAutoParticipantIndex, probed on the peer. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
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
