<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="tabular-zero">
  <sampling samples="4"/>
  <param name="user.level"><tabular values="1 2 3" weights="1 1 1"/></param>
  <param name="user.other">
    <tabular values="1 2 3" weights="0 0 0"/>
  </param>
</scenario>
