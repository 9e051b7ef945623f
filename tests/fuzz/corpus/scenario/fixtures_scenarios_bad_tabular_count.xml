<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="tabular-count">
  <sampling samples="4"/>
  <param name="user.level">
    <tabular values="1 2 3" weights="1 2"/>
  </param>
</scenario>
