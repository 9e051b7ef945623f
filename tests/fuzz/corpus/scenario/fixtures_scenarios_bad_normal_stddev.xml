<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="normal-stddev">
  <sampling samples="4"/>
  <camera>
    <elevation><normal mean="20" stddev="-5" min="0" max="60"/></elevation>
  </camera>
</scenario>
