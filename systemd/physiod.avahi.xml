<?xml version="1.0" standalone='no'?>
<!DOCTYPE service-group SYSTEM "avahi-service.dtd">
<!-- avahi.service(5): physiod's dashboard announced over mDNS/DNS-SD on the gateway's
     network, so that a phone's browser finds it as http://HOSTNAME.local/ (the gateway's
     hostname set to physiod: http://physiod.local/) and service browsers list it. The port
     is the one physiod.socket listens on. Installed as /etc/avahi/services/physiod.service. -->
<service-group>
  <name replace-wildcards="yes">physiod dashboard on %h</name>
  <service>
    <type>_http._tcp</type>
    <port>80</port>
    <txt-record>path=/</txt-record>
  </service>
</service-group>
