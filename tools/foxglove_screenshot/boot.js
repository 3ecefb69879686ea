// Start Studio with one in-memory layout (self.TAGLAND_LAYOUT, from docs/foxglove_layout.json) selected,
// the flight from the page's deep link (?ds=remote-file&ds.url=...&time=...), nothing persisted.
const now = new Date().toISOString();
const layout = { id: "tagland", name: "tagland", permission: "CREATOR_WRITE",
  baseline: { data: self.TAGLAND_LAYOUT, savedAt: now }, working: undefined, syncInfo: undefined };
const layoutStorage = {
  async list() { return [layout]; },
  async get(namespace, id) { return id === layout.id ? layout : undefined; },
  async put(namespace, l) { return l; },
  async delete() {},
  async importLayouts() {},
  async migrateUnnamespacedLayouts() {},
};
const settings = { launchPreference: "web" };
const appConfiguration = {
  get: (key) => settings[key],
  async set(key, value) { settings[key] = value; },
  addChangeListener() {},
  removeChangeListener() {},
};
(async () => {
  localStorage.setItem("studio.profile-data", JSON.stringify({ currentLayoutId: layout.id }));
  await self.initI18n();
  ReactDOM.render(React.createElement(self.App, {
    deepLinks: [window.location.href],
    dataSources: [new self.RemoteDataSourceFactory()],
    appConfiguration, layoutStorage, extensionLoaders: [], enableGlobalCss: true, enableLaunchPreferenceScreen: false,
  }), document.getElementById("root"));
})();
